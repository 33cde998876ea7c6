"""The native module on its own: errors, argument checks, and known answers."""

import numpy as np
import pytest
from conftest import bpy, import_bvh, native_or_skip
from helpers import bone_names, world_positions


@pytest.fixture
def nat():
    return native_or_skip()


def test_error_is_a_value_error(nat):
    assert issubclass(nat.OnbeatError, ValueError)
    assert nat.OnbeatError.__module__.startswith("onbeat_native")


def test_nan_is_rejected_with_frame_and_joint(nat):
    pos = np.zeros((100, 4, 3))
    pos[..., 1] = np.linspace(0, 1, 100)[:, None]
    pos[37, 2, 0] = np.nan
    with pytest.raises(nat.OnbeatError, match=r"frame 37, joint 2"):
        nat.rhythm(pos, input_fps=30.0)


@pytest.mark.parametrize(
    "kwargs, message",
    [
        (dict(input_fps=0.0), "frame rate"),
        (dict(input_fps=30.0, up="w"), "up axis"),
        (dict(input_fps=30.0, root=9), "root index"),
    ],
)
def test_bad_arguments(nat, kwargs, message):
    with pytest.raises(nat.OnbeatError, match=message):
        nat.rhythm(np.zeros((50, 3, 3)), **kwargs)


def test_bad_shape(nat):
    with pytest.raises(nat.OnbeatError, match="shape"):
        nat.features(np.zeros((50, 3, 2)), input_fps=30.0)


def test_bad_weights(nat):
    pos = np.random.default_rng(1).normal(size=(120, 5, 3))
    with pytest.raises(nat.OnbeatError):
        nat.features(pos, input_fps=30.0, weights=[0.5, 0.5, 0.5])


def test_match_points_known_answer(nat):
    beats = [0, 10, 20, 30, 40]
    points = [9, 31]
    assert nat.match_points(beats, points) == [(9, 10), (31, 30)]
    with pytest.raises(nat.OnbeatError):
        nat.match_points([5], [1, 2, 3])
    extended = nat.match_points([0, 10], [1, 11, 21, 29], extend_beats=True, period=10.0)
    assert [b for _, b in extended] == [0, 10, 20, 30]


def test_sample_dancer_tempo(nat, addon, tmp_path):
    """The built-in dancer at 120 BPM (the demo's source), through Blender's importer and
    the add-on's reader: its beats come out at 120 BPM (within 4 %)."""
    path = nat.sample("dancer", str(tmp_path / "dancer.bvh"), bpm=120.0)
    bpy.context.scene.render.fps = 30
    bpy.ops.import_anim.bvh(filepath=str(path), use_fps_scale=True)
    obj = bpy.context.object
    start, end = (int(round(f)) for f in obj.animation_data.action.frame_range)
    pos, root = world_positions(obj, obj.animation_data.action, range(start, end + 1))
    r = nat.rhythm(pos, input_fps=30.0, root=root, names=bone_names(obj))
    assert abs(r["tempo_bpm"] - 120.0) / 120.0 < 0.04, r["tempo_bpm"]
    assert abs(r["afpr"] - 15.0) / 15.0 < 0.04, r["afpr"]
    assert isinstance(r["curve"], np.ndarray) and r["curve"].dtype == np.float64
    # It bounces on every beat: its own periodicity chose the level, and the report puts
    # the double and the half tempo among the other levels, scored below it.
    level = r["level_evidence"]
    assert level["decided_by"] == r["decided_by"] == "periodicity"
    others = {a["relation"]: a for a in level["alternatives"]}
    assert {"double", "half"} <= set(others)
    assert others["double"]["bpm"] == pytest.approx(240.0, rel=0.05)
    assert all(0.0 <= a["relative_score"] < 1.0 for a in others.values())
    with pytest.raises(nat.OnbeatError, match="unknown sample"):
        nat.sample("robot", str(tmp_path / "x.bvh"))


def test_rhythm_accepts_float32_and_lists(nat, addon):
    obj = import_bvh("60_10_scaled.bvh", fps_scale=False, scene_fps=60)
    pos, root = world_positions(obj, obj.animation_data.action, range(1, 601))
    names = bone_names(obj)
    a = nat.rhythm(pos, input_fps=60.0, root=root, names=names)
    b = nat.rhythm(pos.astype(np.float32), input_fps=60.0, root=root, names=names)
    assert len(a["beats"]) >= 5
    assert np.all(np.diff(a["beats"]) > 0)
    # float32 rounding may move an extremum by a frame, not more.
    assert len(a["beats"]) == len(b["beats"])
    assert np.max(np.abs(np.subtract(a["beats"], b["beats"]))) <= 1


def test_gpdm_fit_and_predict(nat):
    """A GPDM of a noisy closed curve in 6-D: training lowers the objective, and the mean
    prediction at the learned latent points gives the training poses back."""
    t = np.linspace(0, 4 * np.pi, 80)
    rng = np.random.default_rng(3)
    basis = rng.normal(size=(2, 6))
    y = np.stack((np.cos(t), np.sin(t)), axis=1) @ basis + 0.01 * rng.normal(size=(80, 6))
    fit = nat.gpdm_fit(y, latent_dim=3, max_iterations=100)
    assert fit["latent"].shape == (80, 3)
    assert fit["objective"] < fit["objective_initial"]
    pred = nat.gpdm_predict(fit["model"], fit["latent"])
    assert pred["poses"].shape == (80, 6) and pred["variance"].shape == (80,)
    assert np.all(pred["variance"] > 0)
    err = np.abs(pred["poses"] - y).mean()
    assert err < 0.1 * y.std(), err
    with pytest.raises(nat.OnbeatError, match="columns"):
        nat.gpdm_predict(fit["model"], np.zeros((2, 5)))
    bad = y.copy()
    bad[4, 2] = np.inf
    with pytest.raises(nat.OnbeatError, match="row 4, column 2"):
        nat.gpdm_fit(bad)


def test_heavy_work_releases_the_gil(nat):
    """While a GPDM trains in another thread, this thread keeps running Python: the
    binding released the GIL. Held, this thread could not run a single bytecode between
    the worker entering the call and leaving it, so it would count (almost) nothing."""
    import sys
    import threading

    t = np.linspace(0, 8 * np.pi, 200)
    y = np.stack((np.cos(t), np.sin(t), np.cos(2 * t), np.sin(3 * t)), axis=1)
    state = {"in_call": False, "done": False}

    def work():
        state["in_call"] = True
        nat.gpdm_fit(y, max_iterations=300, tolerance=0.0)
        state["done"] = True

    # A long switch interval: this thread gets the GIL only when the worker gives it up,
    # which a call that holds it never does.
    interval = sys.getswitchinterval()
    sys.setswitchinterval(1.0)
    try:
        worker = threading.Thread(target=work)
        worker.start()
        spins = 0
        while not state["done"]:
            if state["in_call"]:
                spins += 1
        worker.join()
    finally:
        sys.setswitchinterval(interval)
    assert spins > 10000, spins


def test_unknown_time_map_is_named(nat):
    frames, joints = 90, 2
    pos = np.zeros((frames, joints, 3))
    pos[:, 1, 2] = 1.0
    rot = np.zeros((frames, joints, 4))
    rot[..., 0] = 1.0
    with pytest.raises(nat.OnbeatError, match="interpolation: unknown time map 'bogus'"):
        nat.transfer(
            pos,
            pos,
            rot,
            np.zeros((frames, joints, 3)),
            source_fps=30.0,
            target_fps=30.0,
            joint_names=["root", "head"],
            parents=[-1, 0],
            offsets=np.array([[0.0, 0.0, 0.0], [0.0, 0.0, 1.0]]),
            interpolation="bogus",
        )


def test_rig_channel_conversion_checks_its_input(nat):
    basis = np.tile(np.eye(4), (3, 2, 1, 1))
    rest = np.array([[1.0, 0, 0, 0], [0.0, 0, 0, 1]])
    offsets = np.zeros((2, 3))
    rot, trans = nat.model_channels(basis, bone_index=[0, 1], rest_rotations=rest, offsets=offsets)
    assert rot.shape == (3, 2, 4) and trans.shape == (3, 2, 3)
    assert np.allclose(np.abs(rot[:, 1, 3]), 1.0)  # the rest rotation alone
    with pytest.raises(nat.OnbeatError, match="bone index 5 is not one of the 2 bones"):
        nat.model_channels(basis, bone_index=[0, 5], rest_rotations=rest, offsets=offsets)
    basis[2, 1, 0, 3] = np.inf
    with pytest.raises(nat.OnbeatError, match="frame 2, bone 1 is not finite"):
        nat.model_channels(basis, bone_index=[0, 1], rest_rotations=rest, offsets=offsets)
    with pytest.raises(nat.OnbeatError, match="joint 1: rest rotation"):
        nat.basis_channels(
            rot,
            trans,
            rest_rotations=np.zeros((2, 4)) + [[1, 0, 0, 0], [0, 0, 0, 0]],
            offsets=offsets,
        )


def test_retime_keys_moves_keys_and_names_bad_ones(nat):
    """Twice the speed from output frame 10: keys at half the distance, handle offsets
    halved, values kept; an unsorted key is named with its curve and index."""
    co = np.array([[1.0, 0.0], [13.0, 1.0], [25.0, -1.0]])
    left, right = co - [4.0, 0.0], co + [4.0, 0.0]
    timing = dict(time_map=np.arange(61) / 12.0, fps=24.0, target_start=1.0, output_start=10.0)
    out = nat.retime_keys(co, left, right, [2, 2, 2], **timing, curve="loc[0]")
    assert out["added_count"] == 0 and out["origin"] == [0, 1, 2]
    assert np.allclose(out["co"], [[10.0, 0.0], [16.0, 1.0], [22.0, -1.0]])
    assert np.allclose(out["co"][:, 0] - out["left"][:, 0], 2.0)
    co[2, 0] = 5.0
    with pytest.raises(nat.OnbeatError, match=r"loc\[0\]: key 2"):
        nat.retime_keys(co, left, right, [2, 2, 2], **timing, curve="loc[0]")


def test_progress_is_a_thread_safe_cancel_switch(nat):
    p = nat.Progress()
    assert p.fraction == 0.0 and not p.cancelled and p.stage == ""
    p.cancel()
    assert p.cancelled and issubclass(nat.Cancelled, Exception)
