"""The joint tree of an armature, as onbeat's motion model wants it.

onbeat's model composes a joint's global transform as
``parent_global @ Translation(t) @ Rotation(q)``. Blender composes a pose bone as
``parent_pose @ rest_rel @ Translation(location) @ Rotation(rotation) @ Scale(scale)`` with
``rest_rel = parent.matrix_local^-1 @ bone.matrix_local``. So a bone's onbeat channels are
``t = offset + R_rest_rel @ location`` and ``q = q_rest_rel * q_basis``: the motion handed
to Rust is a faithful forward-kinematics description of the rig (in armature space), and
the re-timed channels convert back to each bone's own location and rotation exactly.
The conversion itself runs in the native module (``model_channels``/``basis_channels``);
this module only reads the rest relations off the armature.
"""

import numpy as np

#: Name of the joint added on top when an armature has several root bones.
VIRTUAL_ROOT = "__onbeat_root__"


class RigTree:
    """Bones of an armature in parent-first order, with their rest relations.

    Attributes: ``names`` (joint names; a virtual root first when the armature has
    several roots), ``parents`` (-1 for joint 0), ``offsets`` (J, 3), ``rest_rot`` (J, 4
    quaternions w, x, y, z), ``bone_index`` (index into ``pose.bones`` per joint, -1 for
    the virtual root), ``virtual_root``.
    """

    def __init__(self, obj):
        bones = obj.data.bones
        index = {b.name: i for i, b in enumerate(bones)}
        roots = [b for b in bones if b.parent is None]
        order = []
        stack = list(reversed(roots))
        while stack:
            b = stack.pop()
            order.append(b)
            stack.extend(reversed(b.children))
        self.virtual_root = len(roots) > 1
        names, parents, offsets, rots, bone_index = [], [], [], [], []
        if self.virtual_root:
            names.append(VIRTUAL_ROOT)
            parents.append(-1)
            offsets.append((0.0, 0.0, 0.0))
            rots.append((1.0, 0.0, 0.0, 0.0))
            bone_index.append(-1)
        position = {}
        for b in order:
            if b.parent is None:
                rel = b.matrix_local.copy()
                parent = 0 if self.virtual_root else -1
            else:
                rel = b.parent.matrix_local.inverted() @ b.matrix_local
                parent = position[b.parent.name]
            position[b.name] = len(names)
            names.append(b.name)
            parents.append(parent)
            offsets.append(tuple(rel.translation))
            rots.append(tuple(rel.to_quaternion()))
            bone_index.append(index[b.name])
        self.names = names
        self.parents = parents
        self.offsets = np.asarray(offsets, dtype=np.float64)
        self.rest_rot = np.asarray(rots, dtype=np.float64)
        self.bone_index = np.asarray(bone_index, dtype=np.int64)

    def __len__(self):
        return len(self.names)

    def motion_channels(self, nat, basis):
        """onbeat channels from pose-bone basis matrices ``basis`` (frames, bones, 4, 4)
        indexed like ``pose.bones``, converted by the native module ``nat``: returns
        rotations (frames, J, 4) and translations (frames, J, 3). Bone scale is not part
        of the model and is left out."""
        return nat.model_channels(
            basis,
            bone_index=self.bone_index.tolist(),
            rest_rotations=self.rest_rot,
            offsets=self.offsets,
        )

    def basis_channels(self, nat, rotations, translations):
        """Inverse of :meth:`motion_channels`: per joint the bone's basis quaternion
        (frames, J, 4) and location (frames, J, 3)."""
        return nat.basis_channels(
            rotations, translations, rest_rotations=self.rest_rot, offsets=self.offsets
        )
