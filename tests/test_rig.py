"""The add-on's conversion between Blender's pose channels and onbeat's motion model:
forward kinematics of the converted channels must give back Blender's own bone heads, and
converting back must give the original basis channels."""

import numpy as np
from conftest import bpy, import_bvh, native_or_skip
from helpers import quat_multiply, quat_rotate, quats_from_matrices


def fk(tree, rotations, translations):
    """Armature-space joint positions of onbeat channels (parent_global @ T(t) @ R(q))."""
    frames, joints = rotations.shape[:2]
    g_rot = np.empty_like(rotations)
    g_pos = np.empty_like(translations)
    for j in range(joints):
        p = tree.parents[j]
        if p < 0:
            g_rot[:, j] = rotations[:, j]
            g_pos[:, j] = translations[:, j]
        else:
            g_rot[:, j] = quat_multiply(g_rot[:, p], rotations[:, j])
            g_pos[:, j] = g_pos[:, p] + quat_rotate(g_rot[:, p], translations[:, j])
    return g_pos


def sample(addon, obj, frames):
    from onbeat_addon import blender_io

    bones = list(range(len(obj.pose.bones)))
    track = blender_io.Track(obj, obj.animation_data.action, frames, bones)
    blender_io.FrameSampler(bpy.context.scene, [track]).run()
    return track


def test_channels_reproduce_blender_heads(addon):
    from onbeat_addon.rig import RigTree

    nat = native_or_skip()
    for name, scale in (("131_01.bvh", True), ("60_10_scaled.bvh", False)):
        obj = import_bvh(name, fps_scale=scale)
        frames = list(range(1, 120, 7))
        track = sample(addon, obj, frames)
        tree = RigTree(obj)
        rot, trans = tree.motion_channels(nat, track.basis)
        pos = fk(tree, rot, trans)
        heads = track.positions[:, tree.bone_index]  # world == armature space here
        size = np.ptp(heads.reshape(-1, 3), axis=0).max()
        err = np.abs(pos - heads).max()
        assert err < 1e-6 * size, f"{name}: FK of the converted channels is off by {err}"
        # The clip moves: a broken reader returning one pose would pass the check above.
        assert np.ptp(heads[:, 0], axis=0).max() > 1e-3 * size


def test_basis_round_trip(addon):
    from onbeat_addon.rig import RigTree

    nat = native_or_skip()
    obj = import_bvh("131_01.bvh")
    track = sample(addon, obj, range(1, 60, 5))
    tree = RigTree(obj)
    rot, trans = tree.motion_channels(nat, track.basis)
    q_basis, loc = tree.basis_channels(nat, rot, trans)
    real = tree.bone_index >= 0
    want_q = quats_from_matrices(track.basis[:, tree.bone_index[real]][..., :3, :3])
    dots = np.abs(np.sum(q_basis[:, real] * want_q, axis=-1))
    assert np.all(dots > 1 - 1e-9)
    assert np.allclose(loc[:, real], track.basis[:, tree.bone_index[real]][..., :3, 3], atol=1e-6)


def test_sampling_restores_assignment_and_frame(addon):
    from onbeat_addon import compat

    obj = import_bvh("131_01.bvh")
    other = bpy.data.actions.new("other")
    original = obj.animation_data.action
    scene = bpy.context.scene
    scene.frame_set(17)
    sample(addon, obj, range(1, 30))
    assert obj.animation_data.action == original
    assert scene.frame_current == 17
    assert compat.action_fcurves(other, obj) == []
