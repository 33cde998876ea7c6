"""A dance with the music it was danced to: the binding (``rhythm(music=...)``,
``transfer(dance_music=...)``), the operator ("Beats From: Dance" with "With Its Music")
and the batch script (``--dance-music``). The music's beats decide level and phase; the
dance's own beats are reported beside them (``music_check``). The dance is the sample
dancer at 100 BPM, the music a synthesized 120 BPM song (beats at 0.5 + k / 2 s), so the
beats used can only be the music's."""

import json

import numpy as np
import pytest
from conftest import bpy, native_or_skip
from helpers import motion_as_target, transfer_checked

SCENE_FPS = 30
DANCE_BPM = 100.0


@pytest.fixture(scope="module")
def files(tmp_path_factory):
    nat = native_or_skip()
    d = tmp_path_factory.mktemp("dance_music")
    song = d / "song120.wav"
    nat.sample("song", str(song), bpm=120.0, seconds=16.0)
    dancer = d / "dancer.bvh"
    nat.sample("dancer", str(dancer), bpm=DANCE_BPM, seconds=12.0)
    walker = d / "walker.bvh"
    nat.sample("walker", str(walker), seconds=6.0)
    truth = 0.5 + 0.5 * np.arange(31)
    return {"song": song, "dancer": dancer, "walker": walker, "truth": truth, "dir": d}


def _near(found, truth, window=0.07):
    return np.array([np.min(np.abs(truth - t)) <= window for t in found])


def test_rhythm_with_music_uses_the_musics_beats_and_checks_the_dance(files):
    nat = native_or_skip()
    m = nat.load_motion(str(files["dancer"]))
    kw = dict(input_fps=m["fps"], up=m["up"], root=m["root"], names=m["joint_names"])
    alone = nat.rhythm(m["positions"], **kw)
    assert alone["music_check"] is None
    with_music = nat.rhythm(m["positions"], music=str(files["song"]), **kw)
    check = with_music["music_check"]
    assert check["decided_by"] == "music"
    assert with_music["decided_by"].startswith("music")
    # The beats are the song's (at the analysis rate), not the dance's 100 BPM.
    assert with_music["tempo_bpm"] == pytest.approx(120.0, abs=2.0)
    fps = with_music["fps"]
    assert _near(np.asarray(with_music["beats"]) / fps, files["truth"], 0.5 / fps + 0.02).all()
    # The dance's own beats are the plain rhythm's, checked against the song.
    assert check["motion_beat_times"] == pytest.approx(np.asarray(alone["beats"]) / alone["fps"])
    assert check["tempo_ratio"] == pytest.approx(DANCE_BPM / 120.0, abs=0.03)
    assert check["level"] == "none"
    assert len(check["offsets"]) == len(check["motion_beat_times"])
    # Between the music's first and last beat, the nearest is at most half a beat away.
    music = check["music_beat_times"]
    inner = [
        o
        for t, o in zip(check["motion_beat_times"], check["offsets"], strict=True)
        if music[0] <= t <= music[-1]
    ]
    assert inner and max(abs(o) for o in inner) <= 0.25 + 1e-9


def test_transfer_with_dance_music_and_its_errors(files):
    nat = native_or_skip()
    d = nat.load_motion(str(files["dancer"]))
    args, common = motion_as_target(nat, files["walker"])
    r = nat.transfer(
        d["positions"],
        *args,
        source_fps=d["fps"],
        source_names=d["joint_names"],
        source_root=d["root"],
        dance_music=str(files["song"]),
        **common,
    )
    assert r["kind"] == "motion" and r["music_check"]["decided_by"] == "music"
    assert _near(np.asarray(r["beat_times"]), files["truth"]).all()
    assert r["beat_times"][-1] <= r["source_seconds"] + 1e-9
    with pytest.raises(nat.OnbeatError, match="dance_music"):
        nat.transfer(None, *args, source_bpm=120.0, dance_music=str(files["song"]), **common)
    with pytest.raises(nat.OnbeatError, match="nothing.wav"):
        nat.transfer(
            d["positions"],
            *args,
            source_fps=d["fps"],
            dance_music=str(files["dir"] / "nothing.wav"),
            **common,
        )


def _scene(files):
    scene = bpy.context.scene
    scene.render.fps = SCENE_FPS
    scene.render.fps_base = 1.0
    scene.frame_start = 1
    scene.frame_end = 12 * SCENE_FPS
    bpy.ops.import_anim.bvh(filepath=str(files["dancer"]), use_fps_scale=True)
    src = bpy.context.object
    bpy.ops.import_anim.bvh(filepath=str(files["walker"]), use_fps_scale=True)
    tgt = bpy.context.object
    p = scene.onbeat
    p.beats_from = "DANCE"
    p.source_object = src
    p.target_object = tgt
    return src, tgt


def test_operator_dance_with_its_music(addon, files):
    native_or_skip()
    _, tgt = _scene(files)
    p = bpy.context.scene.onbeat
    p.dance_music = True
    p.music_from = "FILE"
    p.music_file = str(files["dir"] / "missing.wav")
    why = addon.job.missing(addon.job.Settings.from_props(p), bpy.context.scene)
    assert "missing.wav" in why and "does not exist" in why
    assert not bpy.ops.anim.onbeat_transfer.poll()
    p.music_file = str(files["song"])
    original, _, report, _ = transfer_checked(addon, tgt)
    check = report["music_check"]
    assert check is not None and check["decided_by"] == "music"
    assert report["source"]["music"]["path"] == str(files["song"])
    assert _near(np.asarray(report["beat_times"]), files["truth"]).all()
    assert report["tempo_bpm"] == pytest.approx(120.0, abs=2.0)
    assert "the music's tempo" in p.result_music
    # Off again: the dance's own beats.
    tgt.animation_data.action = original
    p.dance_music = False
    _, _, plain, _ = transfer_checked(addon, tgt)
    assert plain["music_check"] is None
    assert plain["tempo_bpm"] == pytest.approx(DANCE_BPM, rel=0.05)


def test_batch_dance_music(files, tmp_path):
    import subprocess
    import sys

    from conftest import ROOT

    native_or_skip()
    out, rep = tmp_path / "dance.blend", tmp_path / "dance.json"
    script = str(ROOT / "scripts" / "onbeat_batch.py")
    res = subprocess.run(
        [sys.executable, script, "--source-bvh", str(files["dancer"]), "--dance-music",
         str(files["song"]), "--target-bvh", str(files["walker"]), "--out", str(out),
         "--report", str(rep)],
        capture_output=True, text=True, timeout=600,
    )  # fmt: skip
    assert res.returncode == 0, res.stdout[-2000:] + res.stderr[-2000:]
    report = json.loads(rep.read_text())
    assert report["music_check"]["decided_by"] == "music"
    assert _near(np.asarray(report["beat_times"]), files["truth"]).all()
    res = subprocess.run(
        [sys.executable, script, "--bpm", "120", "--dance-music", str(files["song"]),
         "--target-bvh", str(files["walker"]), "--out", str(out)],
        capture_output=True, text=True, timeout=600,
    )  # fmt: skip
    assert res.returncode != 0
