"""Any rig: a real Rigify rig animated on its controls, a Mixamo-style armature (FBX
import conventions), and the same under a game rig's floor root, re-timed by the operator
onto the built-in sample dancer's beats.

What must hold on every rig: a NEW action is assigned and the original is kept, value
for value; the new action keys exactly the channels the original keyed, a key on every
output frame; the deform bones of the new action at an output frame are where the
original puts them at the mapped target time (the report's ``target_times``); and the
re-detected feature points sit on the beats (the criterion of tests/test_operator.py).
"""

import math
import time

import addon_utils
import numpy as np
import pytest
from conftest import bpy, native_or_skip
from helpers import bone_names, fcurve_snapshot, transfer_checked, world_positions
from mathutils import Matrix, Quaternion, Vector

FPS = 24  # Blender's default scene rate (the analysis runs at 30: not a multiple)
CYCLE = 1.0  # seconds per walk cycle (two steps)
SECONDS = 4.0


def import_dancer(nat, tmp_path, seconds=8.0, bpm=100.0):
    path = nat.sample("dancer", str(tmp_path / "dancer.bvh"), bpm=bpm, seconds=seconds)
    bpy.ops.import_anim.bvh(filepath=str(path), use_fps_scale=True)
    return bpy.context.object


def curve_keys(action, obj):
    """(data path, index) -> key frames of every F-curve of ``action``."""
    return {k: co[:, 0] for k, co in fcurve_snapshot(action, obj).items()}


def positions_at(obj, action, frames):
    """World heads of the analysis (deform) bones of ``obj`` animated by ``action`` at
    fractional scene frames (``frame_set`` with a subframe)."""
    from onbeat_addon import blender_io, compat

    bones, root = blender_io.analysis_bones(obj)
    keep = compat.ActionAssignment(obj)
    compat.assign_action(obj, action)
    scene = bpy.context.scene
    current = scene.frame_current
    heads = np.empty(len(obj.pose.bones) * 3)
    out = np.empty((len(frames), len(bones), 3))
    try:
        for i, f in enumerate(frames):
            whole = math.floor(f)
            scene.frame_set(whole, subframe=f - whole)
            world = np.array(obj.matrix_world)
            obj.pose.bones.foreach_get("head", heads)
            h = heads.reshape(-1, 3)[bones]
            out[i] = h @ world[:3, :3].T + world[:3, 3]
    finally:
        keep.restore()
        scene.frame_set(current)
    return out, root


def run_operator(addon, src, tgt, preset="WALK"):
    p = bpy.context.scene.onbeat
    p.source_object, p.target_object = src, tgt
    p.preset = preset
    # The target's own span: these tests compare every output frame with the original
    # at its mapped time (a continuation past the target's end is test_length.py's).
    p.length = "TARGET"
    return transfer_checked(addon, tgt)


def retimed_error(tgt, original, action, report):
    """On every output frame, for the deform bones: ``rel``, the largest distance between
    the new action and the original at the mapped target time (the report's
    target_times), the root's horizontal position taken out of both (the warp
    re-integrates the root's horizontal motion from its velocities); ``drift``, the
    distance between the two roots' horizontal positions; ``chord``, the interpolation
    ambiguity at that time: how far the original at the fractional time is from the
    straight line between its poses at the two whole frames around it (the core sees the
    target at whole frames only and interpolates their channels, Blender evaluates the
    Bezier F-curves in between); ``frac``, the fractional part of the mapped time;
    ``unmapped``, the same distance as ``rel`` to the original at the output frame
    itself (to show the check discriminates)."""
    start = report["output_range"][0]
    ks = np.arange(report["output_frames"])
    first, last = report["target"]["frames"]
    mapped = first + np.asarray(report["target_times"]) * FPS
    new, root = positions_at(tgt, action, start + ks)
    old, _ = positions_at(tgt, original, mapped)
    same, _ = positions_at(tgt, original, np.clip(start + ks, first, last))
    below = np.clip(np.floor(mapped), first, last)
    above = np.clip(below + 1, first, last)
    lo, _ = positions_at(tgt, original, below)
    hi, _ = positions_at(tgt, original, above)
    w = (mapped - below)[:, None, None]
    chord = np.linalg.norm(old - ((1 - w) * lo + w * hi), axis=-1).max(axis=1)
    drift = np.linalg.norm(new[:, root, :2] - old[:, root, :2], axis=-1)
    for p in (new, old, same):
        p[..., :2] -= p[:, root : root + 1, :2].copy()
    rel = np.linalg.norm(new - old, axis=-1).max(axis=1)
    unmapped = np.linalg.norm(same - old, axis=-1).max(axis=1)
    return {
        "rel": rel,
        "drift": drift,
        "chord": chord,
        "frac": mapped - below,
        "unmapped": unmapped,
    }


def check_retimed(tgt, original, action, report):
    """The deform bones of the new action are the original's at the mapped times.

    Tolerances: the core's interpolation of whole-frame channels and Blender's Bezier
    evaluation may differ by about the chord of the motion between the two whole frames
    around the mapped time, so the error must stay within twice that plus 0.5 mm; where
    the mapped time is within 0.02 frames of a whole frame (if any: it depends on the
    map) there is nothing to interpolate, and the poses must agree to 0.5 mm (what 0.02
    frames of the fastest joint moves, well above float rounding)."""
    e = retimed_error(tgt, original, action, report)
    rel, chord, frac = e["rel"], e["chord"], e["frac"]
    whole = (frac < 0.02) | (frac > 0.98)
    speed = np.diff(np.asarray(report["target_times"])) * FPS
    # A real re-timing: the map neither is the identity nor holds the target still.
    assert np.ptp(speed) > 0.1 and np.median(speed) > 0.5, speed
    assert rel[whole].max(initial=0) < 5e-4, rel[whole]
    bad = np.flatnonzero(rel > 2 * chord + 5e-4)
    assert not len(bad), f"frames {bad}: error {rel[bad]} m, chord {chord[bad]} m"
    assert e["unmapped"].max() > 10 * rel.max()
    return {
        "speed": (speed.min(), np.median(speed), speed.max()),
        "whole": (int(whole.sum()), rel[whole].max(initial=0)),
        "rel": rel.max(),
        "rel_median": np.median(rel),
        "chord": chord.max(),
        "drift": e["drift"].max(),
        "unmapped": e["unmapped"].max(),
    }


def summary(name, wall, report, err, offsets, extra=""):
    t = report["timings"]
    lo, med, hi = err["speed"]
    print(
        f"\n{name}: {extra}operator {wall:.2f} s (read {t['read_s']:.2f}, rust "
        f"{t['rust_s']:.2f}, write {t['write_s']:.2f}; {report['output_frames']} output "
        f"frames); time map speed {lo:.2f}..{hi:.2f} (median {med:.2f}); deform bones vs "
        f"original at mapped times: max {err['rel'] * 1e3:.2f} mm (median "
        f"{err['rel_median'] * 1e3:.2f}), at {err['whole'][0]} near-whole mapped frames "
        f"{err['whole'][1] * 1e3:.3f} mm, chord max {err['chord'] * 1e3:.2f} mm, root "
        f"drift max {err['drift'] * 1e3:.1f} mm, unmapped {err['unmapped'] * 1e3:.0f} mm; "
        f"beat-hit offsets {offsets}"
    )


def beat_offsets(nat, tgt, action, report):
    start, end = report["output_range"]
    pos, root = world_positions(tgt, action, range(start, end + 1))
    feats = nat.features(
        pos, input_fps=FPS, fps=report["fps"], preset="walk", root=root, names=bone_names(tgt)
    )
    points = np.asarray(feats["points"])
    return [float(np.min(np.abs(points - beat))) for _, beat in report["matches"]]


def check_beats(offsets):
    # As in tests/test_operator.py: every re-found feature point within 1 analysis frame.
    assert len(offsets) >= 3
    assert max(offsets) <= 1, f"feature points off their beats by {offsets}"


# --------------------------------------------------------------------------- Rigify


def key(pb, prop, frame):
    assert pb.keyframe_insert(prop, frame=frame), (pb.name, prop)


def local_rotation(pb, q_arm):
    """The basis quaternion that rotates bone ``pb`` (whose parent is at rest) by ``q_arm``
    in armature space."""
    rest = pb.bone.matrix_local.to_quaternion()
    return rest.inverted() @ q_arm @ rest


def local_offset(pb, delta):
    """The location moving bone ``pb`` (parent at rest) by ``delta`` in armature space."""
    return pb.bone.matrix_local.to_3x3().inverted() @ Vector(delta)


def foot_track(t, phase, speed, step):
    """Forward distance, lift and toe-up pitch of a foot at time t: planted half a cycle,
    then a swing over two steps with a lift."""
    u = (t - phase) / CYCLE
    k = math.floor(u)
    r = u - k
    s_contact = speed * (phase + k * CYCLE) + step / 2
    if r <= 0.5:
        return s_contact, 0.0, 0.0
    w = (r - 0.5) / 0.5  # 0..1 over the swing
    return s_contact + 2 * step * w, 0.1 * math.sin(math.pi * w), 0.3 * math.sin(math.pi * w)


def animate_rigify_walk(rig):
    """A walk cycle the way an animator keys it on a Rigify rig: torso moving forward
    (-Y) and bobbing, IK feet stepping with a lift and a toe-up pitch, hips and chest
    counter-twisting, FK arms (IK_FK switch keyed to 1) swinging. Default Bezier keys
    every quarter cycle."""
    pose = rig.pose.bones
    rig.animation_data_create().action = bpy.data.actions.new("Walk")
    speed, step = 1.2, 0.6
    for side in "LR":
        pb = pose[f"upper_arm_parent.{side}"]
        pb["IK_FK"] = 1.0
        pb.keyframe_insert('["IK_FK"]', frame=1)
    # The metarig's arms are spread: turn them down to hang 8 degrees off the body.
    arms_down = {}
    for side, sign in (("L", 1), ("R", -1)):
        b = pose[f"upper_arm_fk.{side}"].bone
        hang = Vector((sign * math.sin(0.14), 0.0, -math.cos(0.14)))
        arms_down[side] = (b.tail_local - b.head_local).rotation_difference(hang)
    n = int(SECONDS / CYCLE * 4)
    for i in range(n + 1):
        t = i * CYCLE / 4
        frame = 1 + t * FPS
        ph = 2 * math.pi * t / CYCLE
        torso = pose["torso"]
        torso.location = local_offset(
            torso, (0.02 * math.sin(ph), -speed * t, -0.03 * abs(math.cos(ph)))
        )
        key(torso, "location", frame)
        for name, angle in (("hips", 0.1 * math.sin(ph)), ("chest", -0.07 * math.sin(ph))):
            pb = pose[name]
            pb.rotation_quaternion = local_rotation(pb, Quaternion((0, 0, 1), angle))
            key(pb, "rotation_quaternion", frame)
        for side, phase in (("L", 0.0), ("R", -CYCLE / 2)):
            pb = pose[f"foot_ik.{side}"]
            s, lift, pitch = foot_track(t, phase, speed, step)
            pb.location = local_offset(pb, (0.0, -s, lift))
            pb.rotation_quaternion = local_rotation(pb, Quaternion((1, 0, 0), pitch))
            key(pb, "location", frame)
            key(pb, "rotation_quaternion", frame)
        for side, sign in (("L", 1), ("R", -1)):
            pb = pose[f"upper_arm_fk.{side}"]
            swing = 0.35 * math.cos(ph) * sign
            q = Quaternion((1, 0, 0), swing) @ arms_down[side]
            pb.rotation_quaternion = local_rotation(pb, q)
            key(pb, "rotation_quaternion", frame)
            pb = pose[f"forearm_fk.{side}"]
            pb.rotation_quaternion = Quaternion((1, 0, 0), 0.3 + 0.15 * sign * math.cos(ph))
            key(pb, "rotation_quaternion", frame)
    return rig.animation_data.action


@pytest.fixture
def rigify():
    """Rigify enabled for one test, disabled after. A generated rig comes with its UI
    script (the text rig_ui.py, run as a module, registering panels and operators); its
    classes are unregistered after the test: left registered, bpy 4.5 hangs at
    interpreter exit."""
    addon_utils.enable("rigify", default_set=True)
    yield
    for text in bpy.data.texts:
        if text.use_module and text.name.startswith("rig_ui"):
            text.as_module().unregister()
    addon_utils.disable("rigify", default_set=True)


def generate_rigify():
    bpy.ops.object.armature_human_metarig_add()
    metarig = bpy.context.object
    bpy.ops.object.mode_set(mode="OBJECT")
    bpy.ops.pose.rigify_generate()
    rig = metarig.data.rigify_target_rig
    assert rig is not None and rig.type == "ARMATURE"
    metarig.hide_set(True)
    return rig


def test_rigify_rig(addon, rigify, tmp_path):
    nat = native_or_skip()
    scene = bpy.context.scene
    scene.render.fps, scene.render.fps_base = FPS, 1.0
    t0 = time.perf_counter()
    rig = generate_rigify()
    t_gen = time.perf_counter() - t0
    walk = animate_rigify_walk(rig)
    # Two steps a second onto a 100 BPM dancer: the map must slow the walk down.
    src = import_dancer(nat, tmp_path)
    original, action, report, wall = run_operator(addon, src, rig)
    assert original == walk
    # Controls only: Rigify's deform, original and mechanism bones are never keyed.
    keyed = {path for path, _ in curve_keys(action, rig)}
    assert not [
        p
        for p in keyed
        if p.startswith(('pose.bones["DEF-', 'pose.bones["ORG-', 'pose.bones["MCH-'))
    ]
    # The keyed IK/FK switches (custom properties) follow the time map: FK throughout.
    snap = fcurve_snapshot(action, rig)
    for side in "LR":
        switch = snap[(f'pose.bones["upper_arm_parent.{side}"]["IK_FK"]', 0)]
        assert np.all(switch[:, 1] == 1.0)
    err = check_retimed(rig, original, action, report)
    offsets = beat_offsets(nat, rig, action, report)
    summary("rigify", wall, report, err, offsets, f"generate {t_gen:.1f} s; ")
    check_beats(offsets)


# --------------------------------------------------------------------------- Mixamo

FINGERS = ("Thumb", "Index", "Middle", "Ring", "Pinky")
#: Mixamo's hierarchy (parents first) and the sample walker's joint each bone follows
#: (None: moves with its parent).
MIXAMO = [
    ("Hips", None, "Hips"),
    ("Spine", "Hips", "Spine"),
    ("Spine1", "Spine", "Chest"),
    ("Spine2", "Spine1", None),
    ("Neck", "Spine2", "Neck"),
    ("Head", "Neck", "Head"),
    ("HeadTop_End", "Head", None),
]
for _side in ("Left", "Right"):
    MIXAMO += [
        (f"{_side}Shoulder", "Spine2", f"{_side}Shoulder"),
        (f"{_side}Arm", f"{_side}Shoulder", f"{_side}Arm"),
        (f"{_side}ForeArm", f"{_side}Arm", f"{_side}ForeArm"),
        (f"{_side}Hand", f"{_side}ForeArm", f"{_side}Hand"),
    ]
    for _finger in FINGERS:
        for _k in range(1, 5):
            _parent = f"{_side}Hand" if _k == 1 else f"{_side}Hand{_finger}{_k - 1}"
            MIXAMO.append((f"{_side}Hand{_finger}{_k}", _parent, None))
for _side in ("Left", "Right"):
    MIXAMO += [
        (f"{_side}UpLeg", "Hips", f"{_side}UpLeg"),
        (f"{_side}Leg", f"{_side}UpLeg", f"{_side}Leg"),
        (f"{_side}Foot", f"{_side}Leg", f"{_side}Foot"),
        (f"{_side}ToeBase", f"{_side}Foot", f"{_side}Toe"),
        (f"{_side}Toe_End", f"{_side}ToeBase", None),
    ]
PREFIX = "mixamorig:"
#: The first child of each bone.
MIXAMO_CHILD = {}
for _name, _parent, _ in reversed(MIXAMO):
    MIXAMO_CHILD[_parent] = _name


def walker_frames(walker, frames):
    """World rest and posed matrices of every bone of ``walker``: (bones, 4, 4) and
    (frames, bones, 4, 4)."""
    scene = bpy.context.scene
    world = np.array(walker.matrix_world)
    n = len(walker.pose.bones)
    rest = np.array([world @ np.array(b.matrix_local) for b in walker.data.bones])
    buf = np.empty(n * 16)
    posed = np.empty((len(frames), n, 4, 4))
    for i, f in enumerate(frames):
        scene.frame_set(f)
        walker.pose.bones.foreach_get("matrix", buf)
        posed[i] = world @ buf.reshape(n, 4, 4).transpose(0, 2, 1)
    return rest, posed


def mixamo_rest(walker):
    """World rest heads (metres, Z-up) of the Mixamo bones in a T-pose, sized like the
    walker (whose arms hang down in its rest pose)."""
    heads = {}
    w = {b.name: np.array(walker.matrix_world @ b.head_local) for b in walker.data.bones}
    w_tail = {b.name: np.array(walker.matrix_world @ b.tail_local) for b in walker.data.bones}
    for name, _parent, joint in MIXAMO:
        if joint is not None and "Arm" not in name and "Hand" not in name:
            heads[name] = w[joint]
    heads["Spine2"] = (heads["Spine1"] + heads["Neck"]) / 2
    heads["HeadTop_End"] = w_tail["Head"]
    forward = np.array([0.0, -1.0, 0.0])  # the imported walker faces -Y
    for side in ("Left", "Right"):
        heads[f"{side}Toe_End"] = w_tail[f"{side}Toe"]
        out = w[f"{side}Arm"] - w[f"{side}Shoulder"]
        out[2] = 0
        out /= np.linalg.norm(out)
        heads[f"{side}Arm"] = w[f"{side}Arm"]
        upper = np.linalg.norm(w[f"{side}ForeArm"] - w[f"{side}Arm"])
        lower = np.linalg.norm(w[f"{side}Hand"] - w[f"{side}ForeArm"])
        heads[f"{side}ForeArm"] = heads[f"{side}Arm"] + upper * out
        hand = heads[f"{side}ForeArm"] + lower * out
        heads[f"{side}Hand"] = hand
        for k, finger in enumerate(FINGERS):
            along = out if k else (out + forward) / np.linalg.norm(out + forward)
            base = hand + (0.03 if k == 0 else 0.09) * out + (0.03 - 0.018 * k) * forward
            for j in range(1, 5):
                heads[f"{side}Hand{finger}{j}"] = base + 0.028 * (j - 1) * along
    return heads


def make_mixamo(walker, modes=None, floor_root=False):
    """An armature as Blender's FBX importer leaves a Mixamo character: bones named
    mixamorig:*, lengths in centimetres, Y-up armature space, the object rotated 90
    degrees about X and scaled 0.01; bones pointing at their child with varied rolls,
    quaternion rotation (``modes`` overrides some). With ``floor_root`` a deforming
    ``root`` bone at the world origin on the floor is the Hips' parent, as on Unreal's
    mannequin and other game rigs."""
    heads = mixamo_rest(walker)
    arm = bpy.data.armatures.new("Armature")
    obj = bpy.data.objects.new("Armature", arm)
    bpy.context.scene.collection.objects.link(obj)
    obj.rotation_mode = "XYZ"
    obj.rotation_euler = (math.pi / 2, 0.0, 0.0)
    obj.scale = (0.01, 0.01, 0.01)
    bpy.context.view_layer.update()
    to_arm = np.array(obj.matrix_world.inverted())
    bpy.context.view_layer.objects.active = obj
    obj.select_set(True)
    bpy.ops.object.mode_set(mode="EDIT")
    ebs = {}
    for i, (name, parent, _) in enumerate(MIXAMO):
        eb = arm.edit_bones.new(PREFIX + name)
        head = to_arm[:3, :3] @ heads[name] + to_arm[:3, 3]
        if name in MIXAMO_CHILD:
            tail = to_arm[:3, :3] @ heads[MIXAMO_CHILD[name]] + to_arm[:3, 3]
            if np.linalg.norm(tail - head) < 1.0:
                tail = head + np.array([0.0, 5.0, 0.0])
        else:
            d = head - np.array(ebs[parent].head)
            tail = head + 3.0 * d / np.linalg.norm(d)
        eb.head, eb.tail = head, tail
        eb.roll = ((0.4 + 0.9 * i) % (2 * math.pi)) - math.pi
        if parent is not None:
            eb.parent = ebs[parent]
        ebs[name] = eb
    if floor_root:
        root = arm.edit_bones.new("root")
        root.head = to_arm[:3, 3]
        root.tail = to_arm[:3, :3] @ np.array([0.0, 0.0, 0.1]) + to_arm[:3, 3]
        ebs["Hips"].parent = root
    bpy.ops.object.mode_set(mode="OBJECT")
    for pb in obj.pose.bones:
        pb.rotation_mode = (modes or {}).get(pb.name[len(PREFIX) :], "QUATERNION")
    return obj


def import_walker(nat, tmp_path):
    """The sample walker imported at the scene rate ``FPS``, and the scene frames of its
    ``SECONDS``. The importer turns it to face -Y, as a Mixamo character faces in
    Blender."""
    scene = bpy.context.scene
    scene.render.fps, scene.render.fps_base = FPS, 1.0
    path = nat.sample("walker", str(tmp_path / "walker.bvh"), seconds=SECONDS)
    bpy.ops.import_anim.bvh(filepath=str(path), use_fps_scale=True)
    return bpy.context.object, range(1, int(SECONDS * FPS) + 1)


def rotation_between(a, b):
    return np.array(Vector(a).rotation_difference(Vector(b)).to_matrix())


def animate_mixamo(obj, walker, frames, fbx_channels):
    """Keys on every frame, retargeted from the walker: each bone turns in the world like
    the walker's joint it follows, after a rest-pose correction (T-pose arms onto hanging
    arms). Every bone's rotation (in its own mode) and the Hips' location are keyed; with
    ``fbx_channels`` also every bone's location and scale, as the FBX importer keys a
    Mixamo clip."""
    rest_w, posed_w = walker_frames(walker, frames)
    windex = {b.name: i for i, b in enumerate(walker.data.bones)}
    to_arm = np.array(obj.matrix_world.inverted())
    c = np.array(obj.matrix_world.to_quaternion().to_matrix())  # armature -> world rotation
    bones = obj.data.bones
    rest = {b.name[len(PREFIX) :]: np.array(b.matrix_local) for b in bones}
    # Per bone: the walker joint whose turn it copies, and the rest correction A
    # (armature space) from the bone's rest direction onto the joint's rest direction.
    follow, correction = {}, {}
    for name, parent, joint in MIXAMO:
        if joint is None:
            follow[name], correction[name] = follow[parent], correction[parent]
            continue
        follow[name] = windex[joint]
        b = walker.data.bones[joint]
        if "Arm" in name or name.endswith("Hand"):
            b = walker.data.bones[joint]
            aim = name + "Middle1" if name.endswith("Hand") else MIXAMO_CHILD[name]
            target = np.array(walker.matrix_world.to_3x3() @ (b.tail_local - b.head_local))
            mine = rest[aim][:3, 3] - rest[name][:3, 3]
            correction[name] = rotation_between(mine, c.T @ target)
        else:
            correction[name] = np.eye(3)
    ad = obj.animation_data_create()
    ad.action = bpy.data.actions.new("mixamo.com")
    prev, prev_q = {}, {}
    for fi, f in enumerate(frames):
        pose = {}
        for name, parent, _ in MIXAMO:
            j = follow[name]
            d_world = posed_w[fi, j, :3, :3] @ np.linalg.inv(rest_w[j, :3, :3])
            r = c.T @ d_world @ c @ correction[name] @ rest[name][:3, :3]
            pb = obj.pose.bones[PREFIX + name]
            m = rest[name]
            if parent is None:
                head = to_arm[:3, :3] @ posed_w[fi, windex["Hips"], :3, 3] + to_arm[:3, 3]
                basis_rot = m[:3, :3].T @ r
                pb.location = m[:3, :3].T @ (head - m[:3, 3])
                pb.keyframe_insert("location", frame=f)
                p = np.eye(4)
                p[:3, :3], p[:3, 3] = r, head
            else:
                base = pose[parent] @ np.linalg.inv(rest[parent]) @ m
                basis_rot = base[:3, :3].T @ r
                p = base.copy()
                p[:3, :3] = base[:3, :3] @ basis_rot
                if fbx_channels:
                    pb.keyframe_insert("location", frame=f)
            if fbx_channels:
                pb.keyframe_insert("scale", frame=f)
            pose[name] = p
            q = Matrix(basis_rot.tolist()).to_quaternion()
            if name in prev_q:
                q.make_compatible(prev_q[name])
            prev_q[name] = q
            mode = pb.rotation_mode
            if mode == "QUATERNION":
                pb.rotation_quaternion = q
                pb.keyframe_insert("rotation_quaternion", frame=f)
            elif mode == "AXIS_ANGLE":
                axis, angle = q.to_axis_angle()
                pb.rotation_axis_angle = (angle, *axis)
                pb.keyframe_insert("rotation_axis_angle", frame=f)
            else:
                e = q.to_euler(mode, prev[name]) if name in prev else q.to_euler(mode)
                prev[name] = e
                pb.rotation_euler = e
                pb.keyframe_insert("rotation_euler", frame=f)
    return ad.action


@pytest.mark.parametrize(
    "modes, fbx_channels",
    [
        (None, True),
        (
            {"Spine1": "YZX", "LeftUpLeg": "XYZ", "RightLeg": "ZXY", "LeftForeArm": "AXIS_ANGLE"},
            False,
        ),
    ],
    ids=["fbx-quaternion", "mixed-modes"],
)
def test_mixamo_rig(addon, tmp_path, request, modes, fbx_channels):
    """A Mixamo character as the FBX importer leaves it, its clip keyed on every frame:
    all bones' location, quaternion and scale (``fbx-quaternion``), or only rotations in
    mixed modes (Euler orders, axis-angle) and the Hips' location (``mixed-modes``)."""
    nat = native_or_skip()
    walker, frames = import_walker(nat, tmp_path)
    t0 = time.perf_counter()
    rig = make_mixamo(walker, modes)
    anim = animate_mixamo(rig, walker, frames, fbx_channels)
    t_make = time.perf_counter() - t0
    bpy.data.objects.remove(walker)
    src = import_dancer(nat, tmp_path)
    original, action, report, wall = run_operator(addon, src, rig)
    assert original == anim
    keys = fcurve_snapshot(action, rig)
    # Every bone keyed in its own mode, the Hips' location too; the FBX clip's scale keys
    # (1 throughout) follow the time map.
    props = {"QUATERNION": "rotation_quaternion", "AXIS_ANGLE": "rotation_axis_angle"}
    for pb in rig.pose.bones:
        path = pb.path_from_id(props.get(pb.rotation_mode, "rotation_euler"))
        size = 4 if pb.rotation_mode in props else 3
        assert all((path, i) in keys for i in range(size)), path
        if fbx_channels:
            for i in range(3):
                assert np.allclose(keys[(pb.path_from_id("scale"), i)][:, 1], 1.0)
    hips = rig.pose.bones[PREFIX + "Hips"].path_from_id("location")
    assert all((hips, i) in keys for i in range(3))
    err = check_retimed(rig, original, action, report)
    # The root's horizontal path is re-integrated from its velocities: it stays with the
    # original's (the walk covers about 5 m).
    assert err["drift"] < 0.05, err["drift"]
    offsets = beat_offsets(nat, rig, action, report)
    summary(
        f"mixamo {request.node.callspec.id}", wall, report, err, offsets, f"build {t_make:.1f} s; "
    )
    check_beats(offsets)


def test_game_rig_with_a_floor_root(addon, tmp_path):
    """A game rig: the Mixamo character under a ``root`` bone on the floor at the origin,
    never keyed, the Hips carrying the walk (Unreal's mannequin without root motion).
    The analyses leave such a root out and take the hips in its place, so the operator
    finds the same key moments and matches them to the same beats as on the same rig
    without it (7 matches); the new action is the original at the mapped times. Taken as
    the root, the static bone made the walk's travel count as effort: 2 matches, off the
    plain rig's (the core's test ``a_root_left_on_the_floor_changes_no_feature_point``)."""
    nat = native_or_skip()
    walker, frames = import_walker(nat, tmp_path)
    plain = make_mixamo(walker)
    animate_mixamo(plain, walker, frames, False)
    game = make_mixamo(walker, floor_root=True)
    anim = animate_mixamo(game, walker, frames, False)
    bpy.data.objects.remove(walker)
    src = import_dancer(nat, tmp_path)
    _, _, plain_report, _ = run_operator(addon, src, plain)
    original, action, report, wall = run_operator(addon, src, game)
    assert original == anim
    assert not any(
        path.startswith('pose.bones["root"]') for path, _ in fcurve_snapshot(action, game)
    )
    assert len(report["matches"]) >= 3
    assert report["matches"] == plain_report["matches"]
    err = check_retimed(game, original, action, report)
    offsets = beat_offsets(nat, game, action, report)
    summary("game rig (floor root)", wall, report, err, offsets)
    check_beats(offsets)
