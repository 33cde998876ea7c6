"""The operator anim.onbeat_transfer on real CMU clips, through real Blender."""

import numpy as np
import pytest
from conftest import bpy, native_or_skip
from helpers import bone_names, fcurve_snapshot, scene_with, transfer_checked, world_positions


@pytest.mark.parametrize("length", ["TARGET", "SOURCE"])
@pytest.mark.parametrize("target", ["131_01.bvh", "002_01.bvh"])
def test_transfer_on_cmu(addon, target, length):
    nat = native_or_skip()
    src, tgt = scene_with(target=target)
    p = bpy.context.scene.onbeat
    p.length = length
    # The target's own span is the paper's output, matched by the paper's cost.
    p.match_cost = "DISTANCE" if length == "TARGET" else "PACE"
    _, action, report, _ = transfer_checked(addon, tgt)
    start, end = report["output_range"]
    # The output's feature points, found again with the same weights, sit on the beats.
    pos, root = world_positions(tgt, action, range(start, end + 1))
    feats = nat.features(
        pos, input_fps=60.0, fps=report["fps"], preset="walk", root=root, names=bone_names(tgt)
    )
    points = np.asarray(feats["points"])
    offsets = [np.min(np.abs(points - beat)) for _, beat in report["matches"]]
    assert len(offsets) >= 3
    t = report["timings"]
    print(
        f"\n{target}: {len(offsets)} matched beats, "
        f"offsets {[int(o) for o in offsets]}; "
        f"operator: read {t['read_s']:.3f} s, rust {t['rust_s']:.3f} s, write {t['write_s']:.3f} s "
        f"({report['output_frames']} output frames)"
    )
    if length == "TARGET":
        # The target's own span: every re-found feature point within 1 analysis frame
        # of its beat.
        assert max(offsets) <= 1, f"feature points off their beats by {offsets}"
    else:
        # Continued to the whole dance (looped, paced, the matches refined on the output):
        # measured 30 of 30 (002_01) and 7 of 8 (131_01) within 1 frame, 37 of 38 in all.
        # The one miss is 131_01's first key moment, 2 frames off: the clip starts standing
        # and its lead-in plays at 0.2x, where the output's feature curve is nearly flat.
        off = [o for o in offsets if o > 1]
        assert len(off) <= 1 and max(offsets) <= 2, f"feature points off by {offsets}"
    # The Result panel says which evidence chose the source's beat level and names the
    # runner-up level, the one a Tempo Range around it would take.
    evidence = report["level_evidence"]
    best = evidence["alternatives"][0]
    assert p.result_level == (
        f"{evidence['decided_by']} (next: {best['relation']} at {best['bpm']:.0f} BPM)"
    )
    # Markers for the beats, on the source's timeline.
    names = {m.name for m in bpy.context.scene.timeline_markers}
    assert names == set(report["markers"]) and len(names) == len(report["beats"])


def test_next_level_button_takes_the_runner_up(addon):
    """Last Run's "Use <next level>" sets the Tempo Range the core gives for the runner-up
    level, and the next run takes that level; within it no other level is left, so the
    button goes."""
    native_or_skip()
    src, tgt = scene_with(target="002_01.bvh")
    p = bpy.context.scene.onbeat
    assert not p.use_tempo_range and not bpy.ops.anim.onbeat_use_level.poll()
    _, _, report, _ = transfer_checked(addon, tgt)
    best = report["level_evidence"]["alternatives"][0]
    lo, hi = best["tempo_range"]
    assert lo < best["bpm"] < hi
    assert p.result_next_level == f"{best['relation']} at {best['bpm']:.0f} BPM"
    assert bpy.ops.anim.onbeat_use_level() == {"FINISHED"}
    assert p.use_tempo_range
    assert (p.tempo_min, p.tempo_max) == pytest.approx((lo, hi), rel=1e-6)
    assert bpy.ops.anim.onbeat_transfer() == {"FINISHED"}  # replaces the first result
    taken = dict(addon.job.LAST_REPORT)
    assert lo <= taken["tempo_bpm"] <= hi, (best, taken["tempo_bpm"])
    assert taken["level_evidence"]["decided_by"].startswith("tempo range, ")
    assert p.result_next_level == "" and not bpy.ops.anim.onbeat_use_level.poll()


def test_next_level_button_is_undone(addon):
    """The button changes the panel's settings only, and undo puts them back."""
    p = bpy.context.scene.onbeat
    p.use_tempo_range, p.tempo_min, p.tempo_max = False, 60.0, 180.0
    p.result_next_level, p.result_next_min, p.result_next_max = "double at 182 BPM", 173, 191
    bpy.ops.ed.undo_push(message="before the level")
    assert bpy.ops.anim.onbeat_use_level("EXEC_DEFAULT", True) == {"FINISHED"}
    p = bpy.context.scene.onbeat
    assert p.use_tempo_range and (p.tempo_min, p.tempo_max) == (173.0, 191.0)
    bpy.ops.ed.undo()
    p = bpy.context.scene.onbeat
    assert not p.use_tempo_range and (p.tempo_min, p.tempo_max) == (60.0, 180.0)


def test_undo_restores_scene(addon):
    native_or_skip()
    src, tgt = scene_with(target="002_01.bvh")
    original = tgt.animation_data.action.name
    tgt_name = tgt.name
    actions = sorted(a.name for a in bpy.data.actions)
    bpy.ops.ed.undo_push(message="before onbeat")
    assert bpy.ops.anim.onbeat_transfer("EXEC_DEFAULT", True) == {"FINISHED"}
    assert len(bpy.data.actions) == len(actions) + 1
    bpy.ops.ed.undo()
    assert sorted(a.name for a in bpy.data.actions) == actions
    assert bpy.data.objects[tgt_name].animation_data.action.name == original
    assert not bpy.context.scene.timeline_markers


def _no_new_data(actions_before, markers_before):
    assert set(bpy.data.actions) == actions_before
    assert len(bpy.context.scene.timeline_markers) == markers_before


def test_source_too_short_fails_cleanly(addon):
    native_or_skip()
    src, tgt = scene_with(target="002_01.bvh")
    p = bpy.context.scene.onbeat
    p.use_source_range = True
    p.source_start, p.source_end = 1, 12
    actions, markers = set(bpy.data.actions), len(bpy.context.scene.timeline_markers)
    with pytest.raises(RuntimeError, match="onbeat"):
        bpy.ops.anim.onbeat_transfer()
    _no_new_data(actions, markers)
    assert tgt.animation_data.action.name == "002_01"


def test_target_without_animation_is_refused(addon):
    src, tgt = scene_with(target="002_01.bvh")
    tgt.animation_data.action = bpy.data.actions.new("empty")
    actions = set(bpy.data.actions)
    why = addon.job.missing(addon.job.Settings.from_props(bpy.context.scene.onbeat))
    assert why and "no animation" in why
    assert not bpy.ops.anim.onbeat_transfer.poll()
    with pytest.raises(RuntimeError):
        bpy.ops.anim.onbeat_transfer()
    _no_new_data(actions, 0)
    tgt.animation_data_clear()
    why = addon.job.missing(addon.job.Settings.from_props(bpy.context.scene.onbeat))
    assert why and "has no action" in why


def test_mesh_instead_of_armature_is_refused(addon):
    src, tgt = scene_with(target="002_01.bvh")
    mesh = bpy.data.objects.new("Cube", bpy.data.meshes.new("Cube"))
    bpy.context.scene.collection.objects.link(mesh)
    p = bpy.context.scene.onbeat
    p.target_object = mesh
    actions = set(bpy.data.actions)
    why = addon.job.missing(addon.job.Settings.from_props(p))
    assert why and "not an armature" in why
    assert not bpy.ops.anim.onbeat_transfer.poll()
    with pytest.raises(RuntimeError):
        bpy.ops.anim.onbeat_transfer()
    _no_new_data(actions, 0)


def test_cancel_midway_leaves_nothing(addon):
    """What Esc does in the modal run: stop between chunks and undo everything."""
    src, tgt = scene_with(target="002_01.bvh")
    scene = bpy.context.scene
    scene.frame_set(5)
    actions = set(bpy.data.actions)
    run = addon.job.TransferJob(scene, addon.job.Settings.from_props(scene.onbeat))
    steps = run.steps()
    progress = [next(steps) for _ in range(3)]
    assert progress == sorted(progress) and 0 < progress[-1] < 1
    run.cancel()
    assert set(bpy.data.actions) == actions
    assert src.animation_data.action.name == "60_10_scaled"
    assert tgt.animation_data.action.name == "002_01"
    assert scene.frame_current == 5


def test_gpdm_method_is_seeded(addon):
    """--method gpdm through the panel's settings: per-frame variance in the report, and
    the same seed gives the same keys."""
    native_or_skip()
    src, tgt = scene_with(target="002_01.bvh")
    p = bpy.context.scene.onbeat
    p.method = "GPDM"
    p.seed = 7
    keys = []
    for _ in range(2):
        assert bpy.ops.anim.onbeat_transfer() == {"FINISHED"}
        report = dict(addon.job.LAST_REPORT)
        assert report["method"] == "gpdm"
        var = np.asarray(report["variance"])
        assert (
            var.shape == (report["output_frames"],)
            and np.all(np.isfinite(var))
            and np.all(var >= 0)
        )
        keys.append(fcurve_snapshot(tgt.animation_data.action, tgt))
    assert keys[0].keys() == keys[1].keys()
    for k in keys[0]:
        assert np.array_equal(keys[0][k], keys[1][k]), k


def test_time_map_setting_reaches_the_warp(addon):
    """The panel's Time Map: a linear map runs at constant speed between matched points,
    the steady default holds the speed around each one instead."""
    native_or_skip()
    src, tgt = scene_with(target="002_01.bvh")
    p = bpy.context.scene.onbeat
    speeds = {}
    for name in ("LINEAR", "STEADY"):
        p.interpolation = name
        assert bpy.ops.anim.onbeat_transfer() == {"FINISHED"}
        report = dict(addon.job.LAST_REPORT)
        assert report["interpolation"] == name.lower()
        times = np.asarray(report["target_times"])
        speeds[name] = np.diff(times) * report["output_fps"]
    # Between the first two matched beats (output frames at the analysis rate).
    fps, out_fps = report["fps"], report["output_fps"]
    a, b = (int(round(report["matches"][k][1] * out_fps / fps)) for k in (0, 1))
    lin, steady = speeds["LINEAR"][a + 1 : b - 1], speeds["STEADY"][a + 1 : b - 1]
    assert np.ptp(lin) < 1e-6 * lin.max(), "linear: one speed per segment"
    assert np.ptp(steady) > 1e-3, "steady: the speed changes between the points"


def test_failure_while_writing_leaves_nothing(addon, monkeypatch):
    """A failure after the new action was written (here: in the markers) removes it
    again, gives the target its original action back and leaves the earlier markers."""
    native_or_skip()
    src, tgt = scene_with(target="002_01.bvh")
    original = tgt.animation_data.action
    actions = set(bpy.data.actions)

    scene = bpy.context.scene
    assert bpy.ops.anim.onbeat_transfer() == {"FINISHED"}  # earlier markers and result
    tgt.animation_data.action = original
    original.use_fake_user = False
    markers = sorted((m.name, m.frame) for m in scene.timeline_markers)
    actions = set(bpy.data.actions)

    def boom(self, *args):
        raise RuntimeError("disk full")

    monkeypatch.setattr(addon.results.ResultWriter, "markers", boom)
    with pytest.raises(RuntimeError, match="internal error"):
        bpy.ops.anim.onbeat_transfer()
    assert set(bpy.data.actions) == actions
    assert tgt.animation_data.action == original
    assert not original.use_fake_user
    assert sorted((m.name, m.frame) for m in scene.timeline_markers) == markers
