"""Any rig, any rotation mode: a hand-built armature whose bones use quaternions,
axis-angle and a non-default Euler order is re-timed, and the new action keys each bone
in its own mode with the pose of the original at the mapped target time."""

import math

import numpy as np
from conftest import bpy, native_or_skip
from helpers import quats_from_matrices
from mathutils import Quaternion

MODES = {"root": "QUATERNION", "a": "AXIS_ANGLE", "b": "YXZ", "c": "QUATERNION"}
PROPS = {
    "QUATERNION": "rotation_quaternion",
    "AXIS_ANGLE": "rotation_axis_angle",
    "YXZ": "rotation_euler",
}


def make_rig(frames, fps):
    arm = bpy.data.armatures.new("Rig")
    obj = bpy.data.objects.new("Rig", arm)
    bpy.context.scene.collection.objects.link(obj)
    bpy.context.view_layer.objects.active = obj
    bpy.ops.object.mode_set(mode="EDIT")
    eb = arm.edit_bones
    root = eb.new("root")
    root.head, root.tail = (0, 0, 1.0), (0, 0, 1.4)
    a = eb.new("a")
    a.head, a.tail, a.parent, a.roll = (0, 0, 1.4), (0, 0.3, 1.9), root, 0.3
    b = eb.new("b")
    b.head, b.tail, b.parent, b.use_connect = a.tail, (0.2, 0.5, 2.2), a, True
    c = eb.new("c")
    c.head, c.tail, c.parent = (0.25, 0.5, 2.25), (0.4, 0.6, 2.5), b
    bpy.ops.object.mode_set(mode="OBJECT")
    for name, mode in MODES.items():
        obj.pose.bones[name].rotation_mode = mode
    obj.animation_data_create().action = bpy.data.actions.new("Swing")
    for f in range(frames):
        ph = 2 * math.pi * f / fps  # one swing a second
        for k, (name, mode) in enumerate(MODES.items()):
            pb = obj.pose.bones[name]
            q = Quaternion((1.0, 0.3 * k, 0.2), 0.5 * math.sin(ph + k))
            if mode == "QUATERNION":
                pb.rotation_quaternion = q
            elif mode == "AXIS_ANGLE":
                axis, angle = q.to_axis_angle()
                pb.rotation_axis_angle = (angle, *axis)
            else:
                pb.rotation_euler = q.to_euler(mode)
            pb.keyframe_insert(PROPS[mode], frame=f + 1)
        pb = obj.pose.bones["root"]
        pb.location = (0.0, 0.05 * math.sin(2 * ph), 0.01 * f)
        pb.keyframe_insert("location", frame=f + 1)
    return obj


def basis_quats(obj, action, frames):
    out = []
    scene = bpy.context.scene
    ad = obj.animation_data
    keep = ad.action
    ad.action = action
    for f in frames:
        whole = math.floor(f)
        scene.frame_set(whole, subframe=f - whole)
        m = np.array([np.array(obj.pose.bones[n].matrix_basis) for n in MODES])
        out.append(quats_from_matrices(m[:, :3, :3]))
    ad.action = keep
    return np.array(out)


def test_rotation_modes_round_trip(addon, tmp_path):
    nat = native_or_skip()
    fps = 30
    scene = bpy.context.scene
    scene.render.fps = fps
    dancer = nat.sample("dancer", str(tmp_path / "dancer.bvh"), bpm=120.0)
    bpy.ops.import_anim.bvh(filepath=str(dancer), use_fps_scale=True)
    src = bpy.context.object
    rig = make_rig(240, fps)
    original = rig.animation_data.action
    p = scene.onbeat
    p.source_object, p.target_object = src, rig
    p.preset = "DANCE"
    assert bpy.ops.anim.onbeat_transfer() == {"FINISHED"}
    report = dict(addon.job.LAST_REPORT)
    action = rig.animation_data.action
    assert action != original
    from onbeat_addon import compat

    paths = {(fc.data_path, fc.array_index) for fc in compat.action_fcurves(action, rig)}
    for name, mode in MODES.items():
        size = 3 if mode == "YXZ" else 4
        for i in range(size):
            assert (f'pose.bones["{name}"].{PROPS[mode]}', i) in paths, (name, mode)
    assert ('pose.bones["a"].rotation_quaternion', 0) not in paths

    start = report["output_range"][0]
    ks = np.arange(0, report["output_frames"], 9)
    times = np.asarray(report["target_times"])[ks]
    new = basis_quats(rig, action, start + ks)
    old = basis_quats(rig, original, 1 + times * fps)
    # Root: its heading and horizontal motion are re-integrated; compare the others.
    dots = np.abs(np.sum(new[:, 1:] * old[:, 1:], axis=-1)).clip(0, 1)
    angles = 2 * np.arccos(dots)
    assert angles.max() < 0.02, angles.max()
    # The swing really moves: a writer that keyed the rest pose would fail above.
    swing = 2 * np.arccos(np.abs(old[:, 1:, 0]).clip(0, 1))
    assert swing.max() > 0.3, swing.max()
