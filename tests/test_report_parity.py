"""The binding's transfer result is the CLI's report, key for key and value for value,
on the same input files (read by the same loader: ``onbeat_native.load_motion``)."""

import json
import subprocess

import numpy as np
import pytest
from conftest import native_or_skip
from test_cli_parity import cli

# Keys that name the inputs or time the run: the same keys, not the same values.
NAMES_AND_TIMES = {"source", "target", "seconds"}
# The same inside the nested summaries.
NESTED_TIMES = {"gpdm.training_seconds"}
# The re-timed channels: the CLI writes them to its BVH instead.
CHANNELS = {"rotations", "translations"}


def run(*args):
    res = subprocess.run([str(cli()), *map(str, args)], capture_output=True, text=True)
    assert res.returncode == 0, res.stderr


def binding_transfer(nat, source, target, **options):
    s, t = nat.load_motion(source), nat.load_motion(target)
    return nat.transfer(
        s["positions"],
        t["positions"],
        t["rotations"],
        t["translations"],
        source_fps=s["fps"],
        target_fps=t["fps"],
        joint_names=t["joint_names"],
        parents=t["parents"],
        offsets=t["offsets"],
        source_root=s["root"],
        target_root=t["root"],
        source_names=s["joint_names"],
        target_names=t["joint_names"],
        up=s["up"],
        motion_up=t["up"],
        **options,
    )


def assert_same_value(key, a, b):
    if key in NESTED_TIMES:
        assert isinstance(a, float) and isinstance(b, float), key
    elif isinstance(b, dict):
        assert a.keys() == b.keys(), key
        for k in b:
            assert_same_value(f"{key}.{k}", a[k], b[k])
    elif isinstance(b, list) and any(isinstance(x, dict) for x in b):
        assert len(a) == len(b), key
        for i, (x, y) in enumerate(zip(a, b, strict=True)):
            assert_same_value(f"{key}[{i}]", x, y)
    elif b is None or isinstance(b, str):
        assert a == b, key
    else:
        np.testing.assert_allclose(
            np.asarray(a, dtype=float), np.asarray(b, dtype=float), rtol=1e-9, atol=1e-12
        )


# gpdm: GPDM training amplifies rounding-level input differences into another local
# optimum, so this case needs the binding's target motion to be the loader's bit for bit
# (it was not: the quaternions were normalised again, moving their last bits).
# length "target": the paper's span, where a short source's beats are extended by its period
# (--extend-beats), so `beats` differs from `source_beats`. length "source" (the default):
# the walker is cut or continued to the dancer's length, its own report fields compared.
@pytest.mark.parametrize(
    ("method", "length"), [("warp", "target"), ("gpdm", "target"), ("warp", "source")]
)
def test_binding_result_is_the_cli_report(tmp_path, method, length):
    nat = native_or_skip()
    dancer, walker = tmp_path / "dancer.bvh", tmp_path / "walker.bvh"
    # A short source: fewer beats than the walker has feature points.
    run("sample", "dancer", "-o", dancer, "--bpm", "100", "--seconds", "5", "--seed", "2")
    run("sample", "walker", "-o", walker, "--seconds", "10", "--seed", "2")
    report = tmp_path / "report.json"
    run(
        "transfer",
        dancer,
        walker,
        "-o",
        tmp_path / "out.bvh",
        "--extend-beats",
        "--method",
        method,
        "--length",
        length,
        "--report",
        report,
    )
    theirs = json.loads(report.read_text())
    ours = binding_transfer(nat, dancer, walker, extend_beats=True, method=method, length=length)

    assert set(ours) - CHANNELS == set(theirs)
    assert theirs["length"] == length
    if length == "target":
        assert len(theirs["beats"]) > len(theirs["source_beats"]), "the beats were not extended"
    else:
        assert theirs["output_seconds"] == pytest.approx(theirs["source_seconds"], abs=0.05)
    for key in set(theirs) - NAMES_AND_TIMES:
        assert_same_value(key, ours[key], theirs[key])
    # The binding times the stages it runs; the CLI adds its loading and writing.
    assert {"rhythm", "features", "matching", "retime", "total"} <= set(ours["seconds"])
    assert set(ours["seconds"]) <= set(theirs["seconds"])
    assert ours["rotations"].shape[0] == theirs["output_frames"]
    if method == "gpdm":
        assert (
            theirs["gpdm"]["iterations"] > 0 and len(theirs["variance"]) == theirs["output_frames"]
        )


def test_names_are_the_clis_choices():
    nat = native_or_skip()
    names = nat.names()
    assert names["method"][0] == "warp" and "gpdm" in names["method"]
    assert names["interpolation"] == ["steady", "linear", "cubic", "quintic"]
    assert names["preset"] == ["walk", "run", "dance"]
    assert names["axis"] == ["x", "y", "z"]
    help_text = subprocess.run(
        [str(cli()), "transfer", "--help"], capture_output=True, text=True
    ).stdout
    for kind in ("method", "interpolation", "preset"):
        for name in names[kind]:
            assert name in help_text, (kind, name)
