"""The same retiming through the add-on and through the CLI gives the same motion."""

import json
import os
import subprocess
from pathlib import Path

import numpy as np
import pytest
from conftest import CMU, ROOT, bpy, native_or_skip
from helpers import every_other_frame, scene_with, world_positions


def cli():
    path = Path(os.environ.get("ONBEAT_CLI", ROOT / "target" / "release" / "onbeat"))
    if not path.exists():
        if os.environ.get("ONBEAT_REQUIRE_NATIVE"):
            pytest.fail(f"the onbeat CLI is not built: {path}")
        pytest.skip(f"the onbeat CLI is not built: {path}")
    return path


def test_addon_and_cli_agree(addon, tmp_path):
    native_or_skip()
    exe = cli()
    out_bvh, rep = tmp_path / "cli.bvh", tmp_path / "cli.json"
    # The add-on reads the 120 fps walk at the 60 fps scene's frames: the CLI is given the
    # same samples, so that both front ends run the pipeline on the same data. How much
    # the matching itself depends on the rate is measured apart (rust/onbeat/examples/
    # resample_stability.rs): a frame's rounding can move a loop point and, near a speed
    # bound, the chain of matched beats.
    walk = every_other_frame(CMU / "131_01.bvh", tmp_path / "131_01_60fps.bvh")
    res = subprocess.run(
        [
            str(exe),
            "transfer",
            str(CMU / "60_10_scaled.bvh"),
            str(walk),
            "-o",
            str(out_bvh),
            "--source-fps",
            "60",
            "--preset",
            "walk",
            "--report",
            str(rep),
        ],
        capture_output=True,
        text=True,
    )
    assert res.returncode == 0, res.stderr
    cli_report = json.loads(rep.read_text())

    src, tgt = scene_with(target="131_01.bvh")
    assert bpy.ops.anim.onbeat_transfer() == {"FINISHED"}
    ours = dict(addon.job.LAST_REPORT)
    # Same analysis: Blender stores keys as float32, so an extremum may move by a frame.
    assert len(ours["beats"]) == len(cli_report["beats"])
    assert np.max(np.abs(np.subtract(ours["beats"], cli_report["beats"]))) <= 1
    assert len(ours["matches"]) == len(cli_report["matches"])
    # A key moment in the k-th copy of a loop may be k frames further off (a loop a frame
    # longer or shorter, as for the joins below).
    joins = np.asarray(cli_report["continuation"]["joins"]) * cli_report["fps"]
    copies = np.searchsorted(joins, np.asarray(cli_report["matches"])[:, 1])
    offset = np.abs(np.subtract(ours["matches"], cli_report["matches"]))
    assert np.all(offset[:, 1] <= 1), offset[:, 1]
    assert np.all(offset[:, 0] <= 1 + copies), (offset[:, 0], copies)

    # Same continuation: the output covers the salsa (19.9 s) by looping the 8.3 s walk.
    # Float32 keys may move a loop point by a frame, and each loop may then be a frame
    # longer or shorter. A join's output time comes from the time map, whose knots are
    # the matches in analysis frames: join k within k + 1 analysis frames.
    frame = 1.0 / ours["output_fps"]
    step = 1.0 / cli_report["fps"]
    mine, theirs = ours["continuation"], cli_report["continuation"]
    assert mine["kind"] == theirs["kind"] == "loop"
    assert ours["output_seconds"] == pytest.approx(cli_report["output_seconds"], abs=frame)
    for key in ("loop_start", "loop_end"):
        assert abs(mine[key] - theirs[key]) <= frame + 1e-9, key
    assert len(mine["joins"]) == len(theirs["joins"]) > 0
    for k, (a, b) in enumerate(zip(mine["joins"], theirs["joins"], strict=True)):
        assert abs(a - b) <= (k + 1) * step + 1e-9, (k, a, b)

    # Same motion: the CLI's BVH, imported by the same importer, against our action,
    # compared in world space at the CLI's output times, up to the first loop join (after
    # it the two may be a loop-point frame apart, checked above).
    start, end = ours["output_range"]
    end = min(end, start + int(min(mine["joins"][0], theirs["joins"][0]) / frame))
    a_pos, _ = world_positions(tgt, tgt.animation_data.action, range(start, end + 1))
    bpy.ops.import_anim.bvh(filepath=str(out_bvh), use_fps_scale=True)
    other = bpy.context.object
    o_start, o_end = (int(round(f)) for f in other.animation_data.action.frame_range)
    b_pos, _ = world_positions(other, other.animation_data.action, range(o_start, o_end + 1))
    n = len(a_pos)
    # At least 5 s (several steps and key moments) compared.
    assert len(b_pos) >= n >= 5 * ours["output_fps"]
    height = np.ptp(a_pos[..., 2])
    err = np.linalg.norm(a_pos[:n] - b_pos[:n], axis=-1)
    print(
        f"add-on vs CLI: mean {err.mean() / height:.4f}, "
        f"max {err.max() / height:.4f} of body height"
    )
    assert err.mean() < 0.01 * height
    assert err.max() < 0.05 * height
