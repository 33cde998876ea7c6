"""Reading an armature's animation out of Blender and writing keys back, in bulk.

Reading evaluates the scene frame by frame (``scene.frame_set``: setting
``frame_current`` alone does not update the pose), so constraints, drivers and NLA are
honoured, and takes per frame with ``foreach_get``: the world-space bone heads (for the
analysis) and every pose bone's ``matrix_basis`` (for the synthesis: one path for
quaternion, any Euler order and axis-angle bones). Writing uses ``keyframe_points.add``
plus ``foreach_set``: 15-25x faster than ``keyframe_insert``.
"""

import numpy as np
from mathutils import Quaternion

from . import compat

LINEAR = 1  # enum value of 'LINEAR' in FCurve keyframe interpolation
TRANSFORM_PROPS = (
    "location",
    "rotation_quaternion",
    "rotation_euler",
    "rotation_axis_angle",
    "scale",
)


def analysis_bones(obj):
    """Indices into ``pose.bones`` of the bones whose heads drive the analysis: the
    deform bones (a Rigify rig has hundreds of control and mechanism bones that only
    repeat them), or every bone when none deforms. Returns (indices, root position)."""
    bones = obj.data.bones
    chosen = [i for i, b in enumerate(bones) if b.use_deform] or list(range(len(bones)))
    chosen_set = set(chosen)

    def depth(i):
        d, b = 0, bones[i].parent
        while b is not None:
            d += 1 if bones.find(b.name) in chosen_set else 0
            b = b.parent
        return d

    root = min(range(len(chosen)), key=lambda k: (depth(chosen[k]), k))
    return chosen, root


class Track:
    """What to read of one object: ``action`` on ``obj`` over scene ``frames``.

    Filled by :class:`FrameSampler`: ``positions`` (frames, J, 3) world-space heads of the
    bones in ``bones``, ``basis`` (frames, all bones, 4, 4) pose-bone basis matrices."""

    def __init__(self, obj, action, frames, bones):
        self.obj = obj
        self.action = action
        self.frames = list(frames)
        self.bones = np.asarray(bones, dtype=np.int64)
        n = len(obj.pose.bones)
        self.positions = np.empty((len(self.frames), len(self.bones), 3))
        self.basis = np.empty((len(self.frames), n, 4, 4))
        self._row = {f: i for i, f in enumerate(self.frames)}
        self._head = np.empty(n * 3)
        self._mat = np.empty(n * 16)

    def read(self, frame):
        row = self._row.get(frame)
        if row is None:
            return
        pose_bones = self.obj.pose.bones
        world = np.array(self.obj.matrix_world)
        pose_bones.foreach_get("head", self._head)
        heads = self._head.reshape(-1, 3)[self.bones]
        self.positions[row] = heads @ world[:3, :3].T + world[:3, 3]
        pose_bones.foreach_get("matrix_basis", self._mat)
        # foreach_get gives matrices column-major.
        self.basis[row] = self._mat.reshape(-1, 4, 4).transpose(0, 2, 1)


class FrameSampler:
    """Samples several tracks (of DIFFERENT objects) in one pass over the union of their
    frames: each ``frame_set`` evaluates the whole scene anyway, so reading the source and
    the target together costs one evaluation per frame instead of two. A chunk at a time,
    so that a modal operator can report progress and be cancelled between chunks.
    Every object's own animation assignment and the scene's current frame are restored
    when done or closed."""

    def __init__(self, scene, tracks):
        objs = [t.obj for t in tracks]
        if len(set(objs)) != len(objs):
            raise ValueError("one FrameSampler reads each object once; use one per track")
        self.scene = scene
        self.tracks = tracks
        self.frames = sorted(set(f for t in tracks for f in t.frames))
        self._next = 0
        self._assignments = None
        self._frame = scene.frame_current

    @property
    def read(self):
        """Frames evaluated so far."""
        return self._next

    @property
    def done(self):
        return self._next >= len(self.frames)

    def step(self, count=64):
        """Evaluates up to ``count`` more frames; returns the fraction done.

        Each chunk restores the scene's frame and every object's action before it
        returns: between chunks (when the window redraws) the scene looks exactly as
        before the run, and the panel never sees a half-assigned rig."""
        self._assignments = [compat.ActionAssignment(t.obj) for t in self.tracks]
        try:
            for t in self.tracks:
                # A track already read has no action: it is not re-evaluated for nothing.
                unread = self._next < len(self.frames) and self.frames[self._next] <= t.frames[-1]
                compat.assign_action(t.obj, t.action if unread else None)
            end = min(self._next + count, len(self.frames))
            for k in range(self._next, end):
                frame = self.frames[k]
                self.scene.frame_set(frame)
                for t in self.tracks:
                    t.read(frame)
                    if t.obj.animation_data.action is not None and frame >= t.frames[-1]:
                        t.obj.animation_data.action = None
            self._next = end
        finally:
            self.close()
        return self._next / max(len(self.frames), 1)

    def run(self):
        while not self.done:
            self.step(256)
        return self

    def close(self):
        if self._assignments is not None:
            for a in self._assignments:
                a.restore()
            self._assignments = None
            self.scene.frame_set(self._frame)


def keyed_bones(obj, action):
    """Which transform channels the action keys, per bone name: a dict name -> set of
    property names ("location", "rotation_euler", ...). The new action keys the same
    channels of the same bones (with the bone's current rotation mode), so a rig's
    untouched bones stay free for constraints and other layers."""
    keyed = {}
    for fc in compat.action_fcurves(action, obj):
        path = fc.data_path
        if not path.startswith('pose.bones["'):
            continue
        name, _, prop = path[len('pose.bones["') :].partition('"].')
        if prop in TRANSFORM_PROPS:
            keyed.setdefault(name.replace('\\"', '"'), set()).add(prop)
    return keyed


def _put(fc, frames, values):
    n = len(frames)
    kp = fc.keyframe_points
    kp.add(n)
    co = np.empty(2 * n)
    co[0::2] = frames
    co[1::2] = values
    kp.foreach_set("co", co)
    kp.foreach_set("interpolation", np.full(n, LINEAR, dtype=np.int32))
    fc.update()


def _rotation_values(mode, q):
    """A bone's rotation channels in its own mode from quaternions (frames, 4), kept
    continuous over frames (Euler angles unwrapped with a compatible reference)."""
    if mode == "QUATERNION":
        return "rotation_quaternion", q
    if mode == "AXIS_ANGLE":
        out = np.empty((len(q), 4))
        for i, v in enumerate(q):
            axis, angle = Quaternion(v).to_axis_angle()
            out[i] = (angle, axis[0], axis[1], axis[2])
        return "rotation_axis_angle", out
    out = np.empty((len(q), 3))
    prev = None
    for i, v in enumerate(q):
        e = Quaternion(v).to_euler(mode) if prev is None else Quaternion(v).to_euler(mode, prev)
        out[i] = e
        prev = e
    return "rotation_euler", out


def is_dense(fcurves):
    """Whether an action is baked mocap (a key on every frame, or nearly: median spacing
    at most 1.5 frames on its F-curves with more than 2 keys): then re-timing moves no
    hand-set keys, and the result is baked on every output frame, as the original was."""
    gaps = []
    for fc in fcurves:
        n = len(fc.keyframe_points)
        if n > 2:
            co = np.empty(2 * n)
            fc.keyframe_points.foreach_get("co", co)
            gaps.append(np.median(np.diff(co[0::2])))
    return bool(gaps) and float(np.median(gaps)) <= 1.5


#: Handle types after re-timing: automatic handles would be recomputed by Blender and
#: lose the scaled shape, so they become ALIGNED (still smooth and editable); VECTOR
#: handles pointed at neighbours that moved, so they become FREE.
_HANDLE_AFTER = {"AUTO": "ALIGNED", "AUTO_CLAMPED": "ALIGNED", "VECTOR": "FREE"}


def write_retimed(nat, writer, fcurves, time_map, fps, target_start, output_start):
    """Copies every F-curve of the original onto ``writer``'s new action with its keys
    moved through the time map by the native ``retime_keys``: same keys (plus the few the
    map needs), handles scaled by the local speed, interpolation, easing and handle types
    kept (automatic handles become aligned). Returns {"keys": n, "added": n}."""
    total = added = 0
    for fc in fcurves:
        kp = fc.keyframe_points
        n = len(kp)
        if n == 0:
            continue
        co, left, right = (np.empty(2 * n) for _ in range(3))
        kp.foreach_get("co", co)
        kp.foreach_get("handle_left", left)
        kp.foreach_get("handle_right", right)
        interp = np.empty(n, dtype=np.int32)
        kp.foreach_get("interpolation", interp)
        label = f"{fc.data_path}[{fc.array_index}]"
        try:
            out = nat.retime_keys(
                co.reshape(-1, 2),
                left.reshape(-1, 2),
                right.reshape(-1, 2),
                interp.tolist(),
                time_map=time_map,
                fps=fps,
                target_start=float(target_start),
                output_start=float(output_start),
                curve=label,
            )
        except nat.OnbeatError as exc:
            raise ValueError(str(exc)) from exc
        group = fc.group.name if fc.group is not None else ""
        new = writer.fcurve(fc.data_path, fc.array_index, group)
        m = len(out["origin"])
        nk = new.keyframe_points
        nk.add(m)
        nk.foreach_set("co", np.ascontiguousarray(out["co"]).ravel())
        origin = out["origin"]
        nk.foreach_set("interpolation", interp[origin])
        for i, j in enumerate(origin):
            src, dst = kp[j], nk[i]
            dst.easing = src.easing
            dst.type = src.type
            if out["added"][i]:
                dst.handle_left_type = dst.handle_right_type = "ALIGNED"
            else:
                dst.handle_left_type = _HANDLE_AFTER.get(src.handle_left_type, src.handle_left_type)
                dst.handle_right_type = _HANDLE_AFTER.get(
                    src.handle_right_type, src.handle_right_type
                )
        nk.foreach_set("handle_left", np.ascontiguousarray(out["left"]).ravel())
        nk.foreach_set("handle_right", np.ascontiguousarray(out["right"]).ravel())
        new.extrapolation = fc.extrapolation
        new.update()
        total += m
        added += int(out["added_count"])
    return {"keys": total, "added": added}


def write_baked(writer, obj, tree, frames, q_basis, loc, keyed, resample=None):
    """Writes ``writer``'s NEW action on ``obj`` with a key on every frame of ``frames``.

    ``q_basis``/``loc`` (frames, J, 4/3) are the re-timed basis channels per joint of
    ``tree``; ``keyed`` says which channels of which bones to key (see
    :func:`keyed_bones`). ``resample`` optionally maps other F-curves of the original
    action (scale, custom properties...) to their values on the output frames: a list of
    (fcurve, values) pairs."""
    frames = np.asarray(frames, dtype=np.float64)
    pose_bones = obj.pose.bones
    for j, bone_name in enumerate(tree.names):
        props = keyed.get(bone_name)
        if not props or tree.bone_index[j] < 0:
            continue
        pb = pose_bones[bone_name]
        if "location" in props:
            path = pb.path_from_id("location")
            for i in range(3):
                _put(writer.fcurve(path, i, bone_name), frames, loc[:, j, i])
        if props & {"rotation_quaternion", "rotation_euler", "rotation_axis_angle"}:
            prop, values = _rotation_values(pb.rotation_mode, q_basis[:, j])
            path = pb.path_from_id(prop)
            for i in range(values.shape[1]):
                _put(writer.fcurve(path, i, bone_name), frames, values[:, i])
    for fc, values in resample or ():
        group = fc.group.name if fc.group is not None else ""
        _put(writer.fcurve(fc.data_path, fc.array_index, group), frames, values)
