"""scripts/onbeat_batch.py with the bpy module: BVH in, .blend/BVH/report out; and a
clear failure."""

import json
import subprocess
import sys

import pytest
from conftest import CMU, ROOT, bpy, native_or_skip

BATCH = ROOT / "scripts" / "onbeat_batch.py"


def batch(*args):
    """scripts/onbeat_batch.py run by this Python (the bpy module) with ``args``."""
    return subprocess.run(
        [sys.executable, str(BATCH), *map(str, args)],
        capture_output=True,
        text=True,
        timeout=600,
    )


def test_batch_from_bvh(tmp_path):
    native_or_skip()
    out, bvh, rep = tmp_path / "r.blend", tmp_path / "r.bvh", tmp_path / "r.json"
    res = batch(
        "--source-bvh",
        CMU / "60_10_scaled.bvh",
        "--source-fps",
        "60",
        "--target-bvh",
        CMU / "002_01.bvh",
        "--out",
        out,
        "--export-bvh",
        bvh,
        "--report",
        rep,
    )
    assert res.returncode == 0, res.stdout[-2000:] + res.stderr[-2000:]
    assert out.stat().st_size > 0 and bvh.stat().st_size > 0
    report = json.loads(rep.read_text())
    assert report["output_frames"] > 0 and report["matches"]
    # The batch log says which evidence chose the source's beat level.
    best = report["level_evidence"]["alternatives"][0]
    assert (
        f"beat level by {report['level_evidence']['decided_by']} (next: {best['relation']} at "
        in res.stdout
    )
    assert f"{best['relative_score']:.2f} of the score)" in res.stdout
    lo, hi = best["tempo_range"]
    assert f"instead: --tempo-range {lo:.0f}:{hi:.0f}" in res.stdout
    # The exported BVH has one frame per output frame.
    frames = [ln for ln in bvh.read_text().splitlines() if ln.startswith("Frames:")]
    assert frames and int(frames[0].split()[1]) == report["output_frames"]


def test_batch_fails_clearly(tmp_path):
    res = batch(
        "--source-bvh",
        tmp_path / "missing.bvh",
        "--target-bvh",
        CMU / "002_01.bvh",
        "--out",
        tmp_path / "r.blend",
    )
    assert res.returncode == 1
    assert "missing.bvh: no such file" in res.stderr
    assert not (tmp_path / "r.blend").exists()


def test_batch_length_and_pace(tmp_path):
    """--length FRAMES and --match-cost/--min-speed/--max-speed reach the core; a bad
    --length is refused before anything is written."""
    nat = native_or_skip()
    walker = tmp_path / "walker.bvh"
    nat.sample("walker", str(walker), seconds=6.0)
    out, rep = tmp_path / "r.blend", tmp_path / "r.json"
    base = ["--bpm", "100", "--target-bvh", walker]
    res = batch(
        *base,
        "--length",
        "450",
        "--match-cost",
        "pace",
        "--min-speed",
        "0.8",
        "--max-speed",
        "1.25",
        "--out",
        out,
        "--report",
        rep,
    )
    assert res.returncode == 0, res.stdout[-2000:] + res.stderr[-2000:]
    report = json.loads(rep.read_text())
    # 450 frames of the scene's rate, from a 6 s walk: continued.
    assert report["output_frames"] == 450
    assert report["speed"]["min_speed"] == 0.8 and report["speed"]["max_speed"] == 1.25
    assert report["match_cost"] == "pace"
    bad = batch(*base, "--length", "forever", "--out", tmp_path / "bad.blend")
    assert bad.returncode == 1 and "--length 'forever'" in bad.stderr
    assert not (tmp_path / "bad.blend").exists()


def test_batch_continue_with_dynamics(tmp_path):
    """--continue-with dynamics reaches the core: the 6 s walk goes on by its GPDM's
    dynamics (one join, reported), not a loop."""
    nat = native_or_skip()
    walker = tmp_path / "walker.bvh"
    nat.sample("walker", str(walker), seconds=6.0)
    out, rep = tmp_path / "r.blend", tmp_path / "r.json"
    args = ["--bpm", "100", "--target-bvh", walker, "--length", "300"]
    res = batch(*args, "--continue-with", "dynamics", "--out", out, "--report", rep)
    assert res.returncode == 0, res.stdout[-2000:] + res.stderr[-2000:]
    report = json.loads(rep.read_text())
    assert report["output_frames"] == 300
    assert report["continuation"]["kind"] == "dynamics"
    assert len(report["continuation"]["joins"]) == 1


def test_batch_on_objects_of_a_blend(tmp_path):
    """The `blender -b scene.blend --python ... -- --source OBJ --target OBJ:ACTION` form,
    with the bpy module (`--blend` opens the scene first)."""
    native_or_skip()
    scene = tmp_path / "scene.blend"
    make = tmp_path / "make.py"
    make.write_text(
        "import sys, bpy, addon_utils\n"
        "bpy.ops.wm.read_factory_settings(use_empty=True)\n"
        "addon_utils.enable('io_anim_bvh', default_set=True)\n"
        "bpy.context.scene.render.fps = 60\n"
        f"bpy.ops.import_anim.bvh(filepath={str(CMU / '60_10_scaled.bvh')!r}, "
        "use_fps_scale=False)\n"
        f"bpy.ops.import_anim.bvh(filepath={str(CMU / '002_01.bvh')!r}, use_fps_scale=True)\n"
        f"bpy.ops.wm.save_as_mainfile(filepath={str(scene)!r})\n"
        "import os; sys.stdout.flush(); os._exit(0)\n"
    )
    assert (
        subprocess.run([sys.executable, str(make)], capture_output=True, timeout=600).returncode
        == 0
    )
    out, rep = tmp_path / "r.blend", tmp_path / "r.json"
    res = batch(
        "--blend",
        scene,
        "--source",
        "60_10_scaled",
        "--target",
        "002_01:002_01",
        "--out",
        out,
        "--report",
        rep,
        "--no-markers",
    )
    assert res.returncode == 0, res.stdout[-2000:] + res.stderr[-2000:]
    report = json.loads(rep.read_text())
    assert report["action"] == "002_01.onbeat" and report["target"]["action"] == "002_01"
    res = batch(
        "--blend", scene, "--source", "nobody", "--target", "002_01", "--out", tmp_path / "x.blend"
    )
    assert res.returncode == 1 and "no object 'nobody'" in res.stderr


def test_a_blend_written_by_the_oldest_bpy_opens_in_4_2(tmp_path):
    """scripts/demo writes its .blend with bpy 4.2.23 and checks the header it gets:
    4.2 writes "BLENDER-v402" (newer Blenders open it; a 5.0 file does not open in 4.2)."""
    if bpy.app.version[:2] != (4, 2):
        pytest.skip("only bpy 4.2 writes what 4.2 can open")
    bpy.ops.wm.read_factory_settings(use_empty=True)
    path = tmp_path / "a.blend"
    bpy.ops.wm.save_as_mainfile(filepath=str(path))
    assert path.read_bytes()[:12] in (b"BLENDER-v402", b"BLENDER_v402")
