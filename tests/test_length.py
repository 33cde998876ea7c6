"""How long the new action is (issue 12): the panel's Length (Whole Source, Target Only,
Scene End, Frames) and Pace settings, on the sample walker (8 s) and the project's 120 BPM
song (16 s): by default the walk is continued to the end of the song."""

import numpy as np
import pytest
from conftest import bpy, native_or_skip
from helpers import transfer_checked

SCENE_FPS = 30
SONG_SECONDS = 16.0


@pytest.fixture(scope="module")
def files(tmp_path_factory):
    nat = native_or_skip()
    d = tmp_path_factory.mktemp("length")
    song = d / "song120.wav"
    nat.sample("song", str(song), bpm=120.0, seconds=SONG_SECONDS)
    walker = d / "walker.bvh"
    nat.sample("walker", str(walker), seconds=8.0)
    return {"song": song, "walker": walker}


def _scene(files, length, **settings):
    scene = bpy.context.scene
    scene.render.fps = SCENE_FPS
    scene.render.fps_base = 1.0
    scene.frame_start = 1
    scene.frame_end = 300
    bpy.ops.import_anim.bvh(filepath=str(files["walker"]), use_fps_scale=True)
    tgt = bpy.context.object
    p = scene.onbeat
    p.target_object = tgt
    p.beats_from = "MUSIC"
    p.music_from = "FILE"
    p.music_file = str(files["song"])
    p.length = length
    for k, v in settings.items():
        setattr(p, k, v)
    return tgt


def test_whole_source_covers_the_song(addon, files):
    tgt = _scene(files, "SOURCE")
    _, _, report, _ = transfer_checked(addon, tgt)
    start, end = report["output_range"]
    seconds = (end - start) / SCENE_FPS
    print(f"\nwhole source: {report['output_frames']} frames = {seconds:.2f} s of a 16 s song")
    # The song's last beat is at 15.5 s; the output reaches the end of the song.
    assert seconds >= SONG_SECONDS - 2.0 / SCENE_FPS
    assert start == bpy.context.scene.frame_start


def test_a_continued_result_is_baked_even_with_retime_keys(addon, files):
    tgt = _scene(files, "SOURCE")
    _, _, report, _ = transfer_checked(addon, tgt, keys="RETIME")
    assert report["continuation"]["kind"] in ("loop", "hold")
    assert report["keys"]["mode"] == "bake" and report["keys"]["continued"]


def test_target_only_stops_with_the_target(addon, files):
    tgt = _scene(files, "TARGET")
    _, _, report, _ = transfer_checked(addon, tgt)
    seconds = report["output_frames"] / SCENE_FPS
    # The walk is 8 s; played at the allowed speeds it cannot fill the 16 s song.
    assert seconds < SONG_SECONDS - 2.0


def test_scene_end_sets_the_length(addon, files):
    tgt = _scene(files, "SCENE")
    _, _, report, _ = transfer_checked(addon, tgt)
    assert report["output_range"] == [1, 300]


def test_frames_set_the_length(addon, files):
    tgt = _scene(files, "FRAMES", length_frames=200)
    _, _, report, _ = transfer_checked(addon, tgt)
    assert report["output_frames"] == 200


def test_a_scene_ending_before_the_source_is_refused_and_changes_nothing(addon, files):
    _scene(files, "SCENE")
    bpy.context.scene.frame_start = 1
    bpy.context.scene.frame_end = 1
    actions = set(bpy.data.actions)
    with pytest.raises(RuntimeError, match="scene ends at frame 1"):
        bpy.ops.anim.onbeat_transfer()
    assert set(bpy.data.actions) == actions


def test_pace_keeps_the_speed_in_range(addon, files):
    nat = native_or_skip()
    tgt = _scene(files, "SOURCE", match_cost="PACE", min_speed=0.8, max_speed=1.25)
    _, _, report, _ = transfer_checked(addon, tgt)
    speed = np.asarray(report["playback_speed"])
    speed = speed[speed > 0]  # frames holding a pose (none for the cyclic walker)
    inside = np.mean((speed >= 0.8 - 1e-6) & (speed <= 1.25 + 1e-6))
    print(f"\npace 0.8-1.25: {100 * inside:.1f} % of frames inside")
    assert inside >= 0.95
    assert nat.defaults()["match_cost"] == "pace"


def test_an_intro_before_the_first_beat_plays_at_the_walks_own_pace(addon, files):
    # A BPM grid whose first beat comes 6 s into the scene: the walk plays the intro at
    # its own pace and the step it reaches then takes the first beat (it crept through
    # the intro at 0.07x before), and the panel's Length line does not report a wait.
    tgt = _scene(files, "SCENE", beats_from="BPM", bpm=110.0, bpm_offset=6.0)
    _, _, report, _ = transfer_checked(addon, tgt)
    speed = np.asarray(report["playback_speed"])
    intro = speed[: 6 * SCENE_FPS]
    print(f"\nintro of 6 s: slowest {intro.min():.2f}x, first match {report['matches'][0]}")
    assert intro.min() >= 0.67 - 1e-6
    assert report["speed"]["waiting_frames"] == 0
    assert report["matches"][0][1] >= 6 * SCENE_FPS - 1
    assert "waits" not in bpy.context.scene.onbeat.result_length


def test_model_dynamics_continue_the_walk_to_the_end_of_the_song(addon, files):
    """Continue With: Model Dynamics: the walker (8 s) goes on past its end by its GPDM's
    mean dynamics, one join at its end, and still moves there (not a held pose)."""
    nat = native_or_skip()
    assert nat.names()["continue_with"] == ["loop", "dynamics"]
    assert nat.defaults()["continue_with"] == "loop"
    tgt = _scene(files, "SOURCE", continue_with="DYNAMICS")
    _, _, report, _ = transfer_checked(addon, tgt)
    c = report["continuation"]
    start, end = report["output_range"]
    print(f"\ndynamics: {c['kind']}, energy {c['energy']:.2f}, joins {c['joins']}")
    assert c["kind"] == "dynamics" and len(c["joins"]) == 1
    assert c["energy"] > 0.3 and c["still_after"] is None
    assert (end - start) / SCENE_FPS >= SONG_SECONDS - 2.0 / SCENE_FPS


def test_an_unknown_continuation_is_refused_by_name(addon, files):
    nat = native_or_skip()
    tgt = _scene(files, "SOURCE")
    obj_pos = np.zeros((40, 2, 3))
    obj_pos[..., 1] = np.linspace(0.0, 1.0, 40)[:, None]
    with pytest.raises(nat.OnbeatError, match="continue_with"):
        nat.transfer(
            None,
            obj_pos,
            np.tile([1.0, 0.0, 0.0, 0.0], (40, 2, 1)),
            np.zeros((40, 2, 3)),
            target_fps=30.0,
            joint_names=["root", "leg"],
            parents=[-1, 0],
            offsets=np.zeros((2, 3)),
            source_bpm=120.0,
            continue_with="spiral",
        )
    assert tgt.animation_data.action is not None
