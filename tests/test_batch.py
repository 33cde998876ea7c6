"""scripts/onbeat_batch.py with the bpy module: BVH in, .blend/BVH/report out; and a
clear failure."""

import json
import subprocess
import sys

from conftest import CMU, ROOT, native_or_skip

BATCH = ROOT / "scripts" / "onbeat_batch.py"


def test_batch_from_bvh(tmp_path):
    native_or_skip()
    out, bvh, rep = tmp_path / "r.blend", tmp_path / "r.bvh", tmp_path / "r.json"
    res = subprocess.run(
        [sys.executable, str(BATCH), "--source-bvh", str(CMU / "60_10_scaled.bvh"), "--source-fps", "60",
         "--target-bvh", str(CMU / "002_01.bvh"), "--out", str(out), "--export-bvh", str(bvh),
         "--report", str(rep)],
        capture_output=True, text=True, timeout=600)
    assert res.returncode == 0, res.stdout[-2000:] + res.stderr[-2000:]
    assert out.stat().st_size > 0 and bvh.stat().st_size > 0
    report = json.loads(rep.read_text())
    assert report["output_frames"] > 0 and report["matches"]
    # The exported BVH has one frame per output frame.
    frames = [ln for ln in bvh.read_text().splitlines() if ln.startswith("Frames:")]
    assert frames and int(frames[0].split()[1]) == report["output_frames"]


def test_batch_fails_clearly(tmp_path):
    res = subprocess.run(
        [sys.executable, str(BATCH), "--source-bvh", str(tmp_path / "missing.bvh"),
         "--target-bvh", str(CMU / "002_01.bvh"), "--out", str(tmp_path / "r.blend")],
        capture_output=True, text=True, timeout=600)
    assert res.returncode == 1
    assert "missing.bvh: no such file" in res.stderr
    assert not (tmp_path / "r.blend").exists()
