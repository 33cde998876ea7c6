"""Beats from music, a beats file, a BPM grid and markers: the binding (music_beats,
transfer's source_* arguments) and the operator with each "Beats From" choice, on a song
the project synthesizes (beats exactly at 0.5 + k * 60 / bpm s) and the sample walker."""

import os

import numpy as np
import pytest
from conftest import bpy, native_or_skip
from helpers import (
    bone_names,
    fcurve_snapshot,
    motion_as_target,
    transfer_checked,
    world_positions,
)

SCENE_FPS = 30


@pytest.fixture(scope="module")
def files(tmp_path_factory):
    nat = native_or_skip()
    d = tmp_path_factory.mktemp("music")
    song = d / "song120.wav"
    nat.sample("song", str(song), bpm=120.0, seconds=16.0)
    walker = d / "walker.bvh"
    nat.sample("walker", str(walker), seconds=8.0)
    truth = 0.5 + 0.5 * np.arange(31)  # beats up to half a beat before 16 s
    beats = d / "beats.txt"
    beats.write_text("# the song's beats\n" + "\n".join(f"{t:.6f}" for t in truth) + "\n")
    return {"song": song, "walker": walker, "truth": truth, "beats": beats, "dir": d}


def _fmeasure(found, truth, window=0.07):
    hit = sum(np.any(np.abs(truth - t) <= window) for t in found)
    p, r = hit / len(found), sum(np.any(np.abs(found - t) <= window) for t in truth) / len(truth)
    return 2 * p * r / (p + r) if p + r else 0.0


def test_music_beats_finds_the_songs_beats(files):
    nat = native_or_skip()
    m = nat.music_beats(str(files["song"]))
    assert abs(m["tempo_bpm"] - 120.0) < 2.0
    beats = np.asarray(m["beat_times"])
    f = _fmeasure(beats, files["truth"])
    lag = np.mean([min(beats - t, key=abs) for t in files["truth"][2:-2]])
    print(f"\nmusic_beats on the 120 BPM song: F {f:.3f}, mean offset {1000 * lag:+.1f} ms")
    assert f >= 0.95
    assert abs(lag) < 0.01
    assert m["meter"] in (None, 3, 4)
    assert m["duration"] == pytest.approx(16.0, abs=1e-3)
    assert len(m["onset"]) > 0 and m["fps"] > 0


def test_music_beats_errors_name_the_file(files):
    nat = native_or_skip()
    bad = files["dir"] / "broken.wav"
    bad.write_bytes(b"RIFF0000WAVEjunk")
    with pytest.raises(nat.OnbeatError, match="broken.wav"):
        nat.music_beats(str(bad))
    with pytest.raises(nat.OnbeatError, match="nowhere.ogg"):
        nat.music_beats(str(files["dir"] / "nowhere.ogg"))
    with pytest.raises(nat.OnbeatError, match="tempo_range"):
        nat.music_beats(str(files["song"]), tempo_range=(200.0, 100.0))


def _walker_target(nat, files):
    return motion_as_target(nat, files["walker"])


def test_transfer_takes_each_kind_of_source(files):
    nat = native_or_skip()
    args, common = _walker_target(nat, files)
    music = nat.transfer(None, *args, source_music=str(files["song"]), **common)
    assert music["kind"] == "music"
    assert _fmeasure(np.asarray(music["beat_times"]), files["truth"]) >= 0.95
    listed = nat.transfer(None, *args, source_beats=files["truth"], **common)
    assert listed["kind"] == "beats"
    assert np.allclose(listed["beat_times"], files["truth"])
    filed = nat.transfer(None, *args, source_beats_file=str(files["beats"]), **common)
    assert filed["beats"] == listed["beats"]
    grid = nat.transfer(None, *args, source_bpm=120.0, source_offset=0.5, **common)
    assert grid["beat_times"][:4] == pytest.approx([0.5, 1.0, 1.5, 2.0])
    half = nat.transfer(None, *args, source_bpm=120.0, beat_every=2, nudge=0.1, **common)
    assert half["beat_times"][:3] == pytest.approx([0.1, 1.1, 2.1])
    assert half["tempo_bpm"] == pytest.approx(60.0)
    # The key moments land on the grid's beats: the matched beats are grid frames.
    for _, beat in grid["matches"]:
        assert any(abs(beat - round(t * grid["fps"])) == 0 for t in grid["beat_times"])


def test_transfer_source_errors_are_typed(files):
    nat = native_or_skip()
    args, common = _walker_target(nat, files)
    with pytest.raises(nat.OnbeatError, match="exactly one source"):
        nat.transfer(None, *args, **common)
    with pytest.raises(nat.OnbeatError, match="exactly one source"):
        nat.transfer(None, *args, source_bpm=120.0, source_beats=[0.5, 1.0], **common)
    with pytest.raises(nat.OnbeatError, match="source_fps"):
        nat.transfer(args[0], *args, **common)
    with pytest.raises(nat.OnbeatError, match="beat 1"):
        nat.transfer(None, *args, source_beats=[1.0, 0.5, 2.0], **common)
    with pytest.raises(nat.OnbeatError, match="finite"):
        nat.transfer(None, *args, source_beats=[0.5, float("nan")], **common)
    empty = files["dir"] / "empty.beats"
    empty.write_text("# no beats\n")
    with pytest.raises(nat.OnbeatError, match=r"empty.beats.*0 beat"):
        nat.transfer(None, *args, source_beats_file=str(empty), **common)
    bad = files["dir"] / "bad.txt"
    bad.write_text("0.5\n1.0\noops\n")
    with pytest.raises(nat.OnbeatError, match="line 3"):
        nat.transfer(None, *args, source_beats_file=str(bad), **common)
    with pytest.raises(nat.OnbeatError, match="BPM"):
        nat.transfer(None, *args, source_bpm=-1.0, **common)
    with pytest.raises(nat.OnbeatError, match="beat-every"):
        nat.transfer(None, *args, source_bpm=120.0, beat_every=0, **common)


def _scene_with_walker(files):
    scene = bpy.context.scene
    scene.render.fps = SCENE_FPS
    scene.render.fps_base = 1.0
    bpy.ops.import_anim.bvh(filepath=str(files["walker"]), use_fps_scale=True)
    tgt = bpy.context.object
    scene.frame_start = 1
    scene.frame_end = 16 * SCENE_FPS
    p = scene.onbeat
    p.target_object = tgt
    return tgt


def _hits(nat, tgt, action, report):
    """Per match: analysis frames from its beat to the nearest re-found feature point."""
    start, end = report["output_range"]
    pos, root = world_positions(tgt, action, range(start, end + 1))
    feats = nat.features(
        pos,
        input_fps=float(SCENE_FPS),
        fps=report["fps"],
        preset="walk",
        root=root,
        names=bone_names(tgt),
    )
    points = np.asarray(feats["points"])
    return [int(np.min(np.abs(points - beat))) for _, beat in report["matches"]]


@pytest.mark.parametrize("kind", ["MUSIC", "BEATS_FILE", "BPM", "MARKERS"])
def test_operator_with_each_beats_source(addon, files, kind):
    nat = native_or_skip()
    tgt = _scene_with_walker(files)
    scene = bpy.context.scene
    p = scene.onbeat
    p.beats_from = kind
    user_markers = []
    if kind == "MUSIC":
        p.music_from = "FILE"
        p.music_file = str(files["song"])
    elif kind == "BEATS_FILE":
        p.beats_file = str(files["beats"])
    elif kind == "BPM":
        p.bpm, p.bpm_offset = 120.0, 0.5
    else:
        p.marker_prefix = "beat"
        for k, t in enumerate(files["truth"]):
            scene.timeline_markers.new(f"beat{k}", frame=1 + round(t * SCENE_FPS))
        scene.timeline_markers.new("camera cut", frame=100)
        user_markers = sorted((m.name, m.frame) for m in scene.timeline_markers)
    original, action, report, _ = transfer_checked(addon, tgt)
    assert report["kind"] == ("music" if kind == "MUSIC" else "beats")
    assert report["output_range"][0] == scene.frame_start
    found = np.asarray(report["beat_times"])
    if kind == "BPM":
        # The grid spans the target (8 s) and four beats more: the song's first beats.
        assert np.allclose(found, files["truth"][: len(found)]) and found[-1] >= 8.0
    else:
        assert _fmeasure(found, files["truth"]) >= 0.95, found
    d = _hits(nat, tgt, action, report)
    within = np.mean(np.asarray(d) <= 1)
    print(f"\n{kind}: {len(d)} matches, {100 * within:.0f} % within 1 frame ({d})")
    assert len(d) >= 8 and within >= 0.9
    if user_markers:
        # The user's markers are all still there; clearing removes only onbeat's.
        names = {m.name for m in scene.timeline_markers}
        assert {n for n, _ in user_markers} <= names
        assert bpy.ops.anim.onbeat_clear_markers() == {"FINISHED"}
        assert sorted((m.name, m.frame) for m in scene.timeline_markers) == user_markers
        # A second run (from the original again) reads the user's markers only, never
        # onbeat's own.
        tgt.animation_data.action = original
        _, _, again, _ = transfer_checked(addon, tgt)
        assert again["beat_times"] == report["beat_times"]


def test_operator_refuses_missing_music_and_too_few_markers(addon, files):
    native_or_skip()
    tgt = _scene_with_walker(files)
    scene = bpy.context.scene
    p = scene.onbeat
    p.beats_from = "MUSIC"
    p.music_from = "STRIP"
    assert not bpy.ops.anim.onbeat_transfer.poll()
    why = addon.job.missing(addon.job.Settings.from_props(p), scene)
    assert "sound strip" in why
    p.music_from = "FILE"
    p.music_file = str(files["dir"] / "nope.wav")
    why = addon.job.missing(addon.job.Settings.from_props(p), scene)
    assert "nope.wav" in why and "does not exist" in why
    p.beats_from = "MARKERS"
    scene.timeline_markers.new("only one", frame=10)
    why = addon.job.missing(addon.job.Settings.from_props(p), scene)
    assert "1 timeline marker" in why
    # A file that is no music: the run fails with the file's name, nothing is left.
    bad = files["dir"] / "fake.wav"
    bad.write_bytes(b"RIFF0000WAVEjunk")
    p.beats_from = "MUSIC"
    p.music_file = str(bad)
    before = set(bpy.data.actions)
    original = fcurve_snapshot(tgt.animation_data.action, tgt)
    with pytest.raises(RuntimeError, match="fake.wav"):
        bpy.ops.anim.onbeat_transfer()
    assert set(bpy.data.actions) == before
    after = fcurve_snapshot(tgt.animation_data.action, tgt)
    assert all(np.array_equal(after[k], v) for k, v in original.items())
    assert [m.name for m in scene.timeline_markers] == ["only one"]


def test_beats_from_choices_and_sequencer_compat(addon):
    from onbeat_addon import compat, props

    assert [i[0] for i in props.BEATS_FROM] == ["DANCE", "MUSIC", "BEATS_FILE", "BPM", "MARKERS"]
    scene = bpy.context.scene
    assert compat.sound_strips(scene) == []
    scene.sequence_editor_create()
    ed = scene.sequence_editor
    assert hasattr(ed, compat.all_strips_attr())
    assert compat.sound_strips(scene) == []


def test_operator_with_a_sound_strip(addon, files):
    """The sequencer path: the strip's sound decoded by the core from its file, its audio
    time mapped through the strip's start. The bpy module of 4.2 cannot make sound strips
    (no Audaspace); 4.5 and 5.0 can, without playing them."""
    nat = native_or_skip()
    from onbeat_addon import compat

    tgt = _scene_with_walker(files)
    scene = bpy.context.scene
    try:
        strip = compat.new_sound_strip(scene, "song", str(files["song"]), 10)
    except RuntimeError as exc:
        pytest.skip(f"this Blender cannot make sound strips: {exc}")
    p = scene.onbeat
    p.beats_from, p.music_from = "MUSIC", "STRIP"
    assert compat.sound_strips(scene) == [strip]
    _, packed = _run_on_strip(addon, nat, tgt, strip, files)
    # A packed sound is decoded from a temporary copy, removed after the run.
    assert "onbeat-sound-" in packed["source"]["path"]
    assert not os.path.exists(packed["source"]["path"])


def _run_on_strip(addon, nat, tgt, strip, files):
    """Retime onto the song's sound strip (at frame 10), then again with its sound packed
    into the .blend: (report, packed run's report). Audio time 0 is the strip's first
    frame: the output starts there and every beat marker sits at 10 + t * fps."""
    _, action, report, _ = transfer_checked(addon, tgt)
    assert report["kind"] == "music" and report["source"]["strip"] == strip.name
    assert report["output_range"][0] == 10
    for t, frame in zip(report["beat_times"], report["beat_frames"], strict=True):
        assert abs(frame - (10 + t * SCENE_FPS)) <= 1
    assert _fmeasure(np.asarray(report["beat_times"]), files["truth"]) >= 0.95
    d = _hits(nat, tgt, action, report)
    assert np.mean(np.asarray(d) <= 1) >= 0.9, d
    strip.sound.pack()
    tgt.animation_data.action = bpy.data.actions[report["target"]["action"]]
    _, _, packed, _ = transfer_checked(addon, tgt)
    assert packed["beat_times"] == report["beat_times"]
    return report, packed


def test_music_offers_its_other_beat_levels(addon, files):
    """Music's tempo level is the tracker's least certain choice: Last Run names the
    runner-up level of the song (its half or double...) with the button a dance gets, and
    the Tempo Range the button sets makes the next run track the song at that level."""
    native_or_skip()
    tgt = _scene_with_walker(files)
    p = bpy.context.scene.onbeat
    p.beats_from, p.music_from = "MUSIC", "FILE"
    p.music_file = str(files["song"])
    _, _, report, _ = transfer_checked(addon, tgt)
    evidence = report["level_evidence"]
    best = evidence["alternatives"][0]
    assert {a["relation"] for a in evidence["alternatives"]} >= {"half", "double"}
    assert evidence["decided_by"].startswith("music")
    assert p.result_level == f"music (next: {best['relation']} at {best['bpm']:.0f} BPM)"
    assert p.result_next_level == f"{best['relation']} at {best['bpm']:.0f} BPM"
    assert bpy.ops.anim.onbeat_use_level() == {"FINISHED"}
    tgt.animation_data.action = bpy.data.actions[report["target"]["action"]]
    _, _, taken, _ = transfer_checked(addon, tgt)
    assert taken["tempo_bpm"] == pytest.approx(best["bpm"], rel=0.04)
    beats = np.asarray(taken["beat_times"])
    on_grid = np.mean([np.min(np.abs(files["truth"] - t)) <= 0.07 for t in beats])
    if best["bpm"] < report["tempo_bpm"]:
        assert on_grid >= 0.9, beats  # a slower level keeps beats of the song
    assert not taken["level_evidence"]["alternatives"]


def _aud():
    """Blender's audio module: in bpy 4.5 and 5.0 from PyPI, not in 4.2."""
    try:
        import aud
    except ImportError:
        return None
    return aud


def _encode_song(files, out, rate, layout, tool):
    """The test song written to `out` by Blender's aud where this bpy has it (`layout`:
    the names of its channels, sample format, container and codec), else by `tool` (a
    command to which the song's WAV and `out` are appended); skips when neither is here."""
    aud = _aud()
    if aud is not None:
        channels, sample_format, container, codec = (getattr(aud, n) for n in layout)
        sound = aud.Sound(str(files["song"]))
        sound.write(str(out), rate, channels, sample_format, container, codec, 128000, 0)
        return
    import shutil
    import subprocess

    if shutil.which(tool[0]) is None:
        pytest.skip(f"no encoder for {out.suffix} here (neither Blender's aud nor {tool[0]})")
    subprocess.run([*tool, str(files["song"]), str(out)], check=True)


def _temp_sounds():
    import glob
    import tempfile

    return set(glob.glob(os.path.join(tempfile.gettempdir(), "onbeat-sound-*")))


def test_the_core_reads_mp3_aiff_and_the_addons_float_wav(files, tmp_path):
    """MP3 is decoded by the core in the wheel the add-on loads (the crate's feature is on
    there), and the 32-bit float WAV the add-on writes for the sounds it converts is read
    back sample for sample: the song's beats either way."""
    nat = native_or_skip()
    from onbeat_addon import beat_source

    readable = nat.names()["music_extensions"]
    assert {"wav", "flac", "ogg", "aiff", "mp3"} <= set(readable)
    assert "m4a" not in readable
    import wave

    with wave.open(str(files["song"])) as w:
        rate, channels = w.getframerate(), w.getnchannels()
        pcm = np.frombuffer(w.readframes(w.getnframes()), dtype="<i2")
    samples = (pcm.reshape(-1, channels) / 32768.0).astype(np.float32)
    converted = tmp_path / "converted.wav"
    beat_source._write_float_wav(str(converted), samples, rate)
    m = nat.music_beats(str(converted))
    assert m["sample_rate"] == rate and m["duration"] == pytest.approx(16.0, abs=1e-3)
    assert np.array_equal(m["beat_times"], nat.music_beats(str(files["song"]))["beat_times"])
    mp3 = tmp_path / "song.mp3"
    layout = ("CHANNELS_MONO", "FORMAT_S16", "CONTAINER_MP3", "CODEC_MP3")
    _encode_song(files, mp3, rate, layout, ["lame", "--quiet"])
    # The core reads it as it is: no conversion, no temporary file.
    assert beat_source._decodable(str(mp3), None) == (str(mp3), None)
    beats = np.asarray(nat.music_beats(str(mp3))["beat_times"])
    assert _fmeasure(beats, files["truth"]) >= 0.95, beats


def test_the_core_reads_opus_without_blender(files, tmp_path):
    """Opus (as `.opus` and as `.ogg`) is decoded by the core itself: no conversion by
    Blender, no temporary file, and the song's beats come out as from its WAV."""
    nat = native_or_skip()
    from onbeat_addon import beat_source

    assert "opus" in nat.names()["music_extensions"]
    song = tmp_path / "song.opus"
    layout = ("CHANNELS_STEREO", "FORMAT_FLOAT32", "CONTAINER_OGG", "CODEC_OPUS")
    _encode_song(files, song, 48000, layout, ["opusenc", "--quiet"])
    as_ogg = tmp_path / "song.ogg"
    as_ogg.write_bytes(song.read_bytes())
    for path in (song, as_ogg):
        assert beat_source._decodable(str(path), None) == (str(path), None)
        m = nat.music_beats(str(path))
        assert m["sample_rate"] == 48000
        assert m["duration"] == pytest.approx(16.0, abs=0.01)
        assert _fmeasure(np.asarray(m["beat_times"]), files["truth"]) >= 0.95


@pytest.mark.parametrize("ext", ["mka", "ac3"])
def test_operator_with_a_sound_the_core_does_not_read(addon, files, tmp_path, ext):
    """AAC (in Matroska) and AC-3: Blender's own decoder (aud) makes a temporary WAV of
    the sound, removed after the run, and the song's beats come out. Where Blender has no
    audio (bpy 4.2 from PyPI) the choice is refused before a run, naming the file."""
    nat = native_or_skip()
    assert ext not in nat.names()["music_extensions"]
    tgt = _scene_with_walker(files)
    scene = bpy.context.scene
    p = scene.onbeat
    p.beats_from, p.music_from = "MUSIC", "FILE"
    song = tmp_path / f"song.{ext}"
    aud = _aud()
    if aud is None:
        song.write_bytes(b"never decoded here")
        p.music_file = str(song)
        why = addon.job.missing(addon.job.Settings.from_props(p), scene)
        assert f"song.{ext}" in why and "no audio support" in why, why
        assert not bpy.ops.anim.onbeat_transfer.poll()
        bare = tmp_path / "song"
        bare.write_bytes(b"never decoded here")
        p.music_file = str(bare)
        why = addon.job.missing(addon.job.Settings.from_props(p), scene)
        assert "has no file extension" in why, why
        return
    container, codec = {
        "mka": (aud.CONTAINER_MATROSKA, aud.CODEC_AAC),
        "ac3": (aud.CONTAINER_AC3, aud.CODEC_AC3),
    }[ext]
    aud.Sound(str(files["song"])).write(
        str(song), 48000, aud.CHANNELS_STEREO, aud.FORMAT_FLOAT32, container, codec, 128000, 0
    )
    p.music_file = str(song)
    assert addon.job.missing(addon.job.Settings.from_props(p), scene) is None
    before = _temp_sounds()
    _, action, report, _ = transfer_checked(addon, tgt)
    assert report["kind"] == "music" and report["source"]["path"] == str(song)
    found = np.asarray(report["beat_times"])
    assert _fmeasure(found, files["truth"]) >= 0.95, found
    d = _hits(nat, tgt, action, report)
    assert np.mean(np.asarray(d) <= 1) >= 0.9, d
    assert _temp_sounds() == before
    # A file Blender cannot decode either: the run fails naming it, nothing is made.
    bad = tmp_path / f"bad.{ext}"
    bad.write_bytes(b"no sound at all")
    p.music_file = str(bad)
    tgt.animation_data.action = bpy.data.actions[report["target"]["action"]]
    actions = set(bpy.data.actions)
    with pytest.raises(RuntimeError, match=f"bad.{ext}"):
        bpy.ops.anim.onbeat_transfer()
    assert set(bpy.data.actions) == actions
    assert _temp_sounds() == before


def test_operator_with_a_sound_strip_the_core_does_not_read(addon, files, tmp_path):
    """A sound strip of an AAC file (in Matroska), from disk and packed into the .blend:
    Blender's decoder converts it (the packed copy and the WAV share one temporary
    directory, removed after the run) and the strip's start still places the beats."""
    nat = native_or_skip()
    from onbeat_addon import compat

    aud = _aud()
    if aud is None:
        pytest.skip("this Blender has no audio (aud)")
    song = tmp_path / "song.mka"
    aud.Sound(str(files["song"])).write(
        str(song),
        48000,
        aud.CHANNELS_STEREO,
        aud.FORMAT_FLOAT32,
        aud.CONTAINER_MATROSKA,
        aud.CODEC_AAC,
        128000,
        0,
    )
    tgt = _scene_with_walker(files)
    scene = bpy.context.scene
    strip = compat.new_sound_strip(scene, "aac song", str(song), 10)
    p = scene.onbeat
    p.beats_from, p.music_from = "MUSIC", "STRIP"
    before = _temp_sounds()
    _run_on_strip(addon, nat, tgt, strip, files)
    assert _temp_sounds() == before


def _batch(*args):
    import subprocess
    import sys

    from conftest import ROOT

    return subprocess.run(
        [sys.executable, str(ROOT / "scripts" / "onbeat_batch.py"), *map(str, args)],
        capture_output=True,
        text=True,
        timeout=600,
    )


def test_batch_music_bpm_and_beats_file(files, tmp_path):
    import json

    native_or_skip()
    out, rep = tmp_path / "song.blend", tmp_path / "song.json"
    res = _batch(
        "--music", files["song"], "--target-bvh", files["walker"], "--out", out, "--report", rep
    )
    assert res.returncode == 0, res.stdout[-2000:] + res.stderr[-2000:]
    report = json.loads(rep.read_text())
    assert report["kind"] == "music" and report["music"]["path"] == str(files["song"])
    # A sound strip where this Blender can make one, else the report says why not.
    assert report["music"]["sound_strip"] or "no sound strip" in report["music"]["note"]
    assert _fmeasure(np.asarray(report["beat_times"]), files["truth"]) >= 0.95
    res = _batch(
        "--bpm", 90, "--offset", 0.2, "--beat-every", 2, "--target-bvh", files["walker"],
        "--out", out, "--report", rep,
    )  # fmt: skip
    assert res.returncode == 0, res.stderr[-2000:]
    assert json.loads(rep.read_text())["tempo_bpm"] == pytest.approx(45.0)
    bad = tmp_path / "bad.txt"
    bad.write_text("0.5\n1.0\noops\n")
    res = _batch("--beats-file", bad, "--target-bvh", files["walker"], "--out", out)
    assert res.returncode == 1 and "line 3" in res.stderr, res.stderr[-2000:]
