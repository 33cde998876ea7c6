"""Helpers shared by the Blender tests: a scene with a source and a target, F-curve
snapshots, and sampling an armature's world positions through the add-on's reader."""

import time

import numpy as np
from conftest import bpy, import_bvh


def scene_with(source="60_10_scaled.bvh", target="131_01.bvh"):
    """60 fps scene: the salsa source (60 fps data, its header says 120: imported
    unscaled) and a target imported at its own header rate."""
    src = import_bvh(source, fps_scale=False, scene_fps=60)
    tgt = import_bvh(target, fps_scale=True, scene_fps=60)
    p = bpy.context.scene.onbeat
    p.source_object = src
    p.target_object = tgt
    return src, tgt


def every_other_frame(bvh, out):
    """Writes ``bvh`` with every second motion frame only (frame time doubled): the samples
    the add-on reads of a 120 fps BVH imported, fps-scaled, into a 60 fps scene (its keys
    land on half frames; the scene's whole frames are the file's even frames)."""
    lines = bvh.read_text().splitlines()
    at = next(k for k, line in enumerate(lines) if line.strip().upper() == "MOTION")
    frame_time = float(lines[at + 2].split(":")[1])
    frames = [line for line in lines[at + 3 :] if line.strip()][::2]
    header = [f"Frames: {len(frames)}", f"Frame Time: {2 * frame_time:.7f}"]
    out.write_text("\n".join(lines[: at + 1] + header + frames) + "\n")
    return out


def fcurve_snapshot(action, obj):
    """Every key of every F-curve of ``action`` (data path, index) -> (n, 2) array."""
    from onbeat_addon import compat

    snap = {}
    for fc in compat.action_fcurves(action, obj):
        co = np.empty(2 * len(fc.keyframe_points))
        fc.keyframe_points.foreach_get("co", co)
        snap[(fc.data_path, fc.array_index)] = co.reshape(-1, 2)
    return snap


def transfer_checked(addon, tgt, keys="BAKE"):
    """Runs the operator on the scene's settings (target ``tgt``) and checks what every run
    must give: exactly one NEW action, assigned to the target and named in the report;
    the original kept (fake user) and unchanged value for value; the new action keying
    exactly the original's channels, each with a key on every output frame. Returns
    (original, new action, report, operator wall time in seconds). Keys are baked
    (``keys``: the panel's Keys setting; mocap is baked either way)."""
    bpy.context.scene.onbeat.keys = keys
    original = tgt.animation_data.action
    before = fcurve_snapshot(original, tgt)
    actions_before = set(bpy.data.actions)
    assert bpy.ops.anim.onbeat_transfer.poll()
    t0 = time.perf_counter()
    assert bpy.ops.anim.onbeat_transfer() == {"FINISHED"}
    wall = time.perf_counter() - t0
    report = dict(addon.job.LAST_REPORT)
    new = set(bpy.data.actions) - actions_before
    assert len(new) == 1
    action = new.pop()
    assert action.name == report["action"]
    assert tgt.animation_data.action == action
    assert original.name in bpy.data.actions and original.use_fake_user
    after = fcurve_snapshot(original, tgt)
    assert after.keys() == before.keys()
    for key, co in before.items():
        assert np.array_equal(after[key], co), f"original F-curve {key} changed"
    start, end = report["output_range"]
    assert end - start + 1 == report["output_frames"] > 0
    frames = np.arange(start, end + 1, dtype=np.float64)
    keys = fcurve_snapshot(action, tgt)
    assert keys.keys() == before.keys(), "the new action keys other channels than the original"
    for key, co in keys.items():
        assert np.array_equal(co[:, 0], frames), f"{key}: keys are not on every output frame"
    return original, action, report, wall


def world_positions(obj, action, frames):
    """World-space heads of the analysis bones of ``obj`` animated by ``action``."""
    from onbeat_addon import blender_io

    bones, root = blender_io.analysis_bones(obj)
    track = blender_io.Track(obj, action, frames, bones)
    blender_io.FrameSampler(bpy.context.scene, [track]).run()
    return track.positions, root


def bone_names(obj):
    """Names of the analysis bones (the analysis recognises feet and hands by name)."""
    from onbeat_addon import blender_io

    bones, _ = blender_io.analysis_bones(obj)
    return [obj.pose.bones[i].name for i in bones]


def quats_from_matrices(m):
    """Unit quaternions (..., 4: w, x, y, z) of rotation matrices (..., 3, 3), by Blender's
    own mathutils (independent of the native module whose conversion is under test;
    single precision, so about 1e-7 accurate)."""
    from mathutils import Matrix

    flat = np.asarray(m, dtype=np.float64).reshape(-1, 3, 3)
    q = np.array([tuple(Matrix(r.tolist()).to_quaternion()) for r in flat])
    # mathutils works in single precision: renormalise in double.
    q /= np.linalg.norm(q, axis=-1, keepdims=True)
    return q.reshape(np.shape(m)[:-2] + (4,))


def quat_multiply(a, b):
    """Hamilton products a * b of quaternion arrays (..., 4), by mathutils."""
    from mathutils import Quaternion

    a, b = np.broadcast_arrays(np.asarray(a, float), np.asarray(b, float))
    pairs = zip(a.reshape(-1, 4), b.reshape(-1, 4), strict=True)
    out = [tuple(Quaternion(x) @ Quaternion(y)) for x, y in pairs]
    return np.array(out).reshape(a.shape)


def quat_rotate(q, v):
    """Vectors v (..., 3) rotated by quaternions q (..., 4), by mathutils."""
    from mathutils import Quaternion, Vector

    q = np.asarray(q, float)
    v = np.asarray(v, float)
    shape = np.broadcast_shapes(q.shape[:-1], v.shape[:-1])
    q = np.broadcast_to(q, shape + (4,)).reshape(-1, 4)
    v = np.broadcast_to(v, shape + (3,)).reshape(-1, 3)
    out = [tuple(Quaternion(x) @ Vector(y)) for x, y in zip(q, v, strict=True)]
    return np.array(out).reshape(shape + (3,))


def motion_as_target(nat, path):
    """A motion file as the binding's transfer target: its (positions, rotations,
    translations) and the keywords that describe it."""
    m = nat.load_motion(str(path))
    common = dict(
        target_fps=m["fps"],
        joint_names=m["joint_names"],
        parents=m["parents"],
        offsets=m["offsets"],
        target_names=m["joint_names"],
        target_root=m["root"],
        up=m["up"],
        motion_up=m["up"],
    )
    return (m["positions"], m["rotations"], m["translations"]), common
