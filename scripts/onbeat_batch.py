#!/usr/bin/env python3
"""Headless onbeat: re-time a target armature's action onto a source's beats.

Ways to run it, with the same options as the add-on's panel:

  blender -b scene.blend --python scripts/onbeat_batch.py -- \\
      --source OBJ[:ACTION] --target OBJ[:ACTION] --out result.blend
  python scripts/onbeat_batch.py --source-bvh A.bvh --target-bvh B.bvh \\
      [--source-fps F] --out result.blend [--export-bvh OUT.bvh] [--report REPORT.json]
  python scripts/onbeat_batch.py --blend scene.blend --source OBJ --target OBJ --out result.blend
  python scripts/onbeat_batch.py --music SONG.wav --target-bvh WALK.bvh --out result.blend
      (or --bpm N [--offset S], --beats-file BEATS.txt; --beat-every N, --nudge S;
      a dance with its music: --source-bvh DANCE.bvh --dance-music SONG.wav)

(the last ones with the ``bpy`` module from PyPI; BVH files go through Blender's own
importer and exporter). With --music, a real Blender (``blender -b``) puts the song in
the saved .blend as a sound strip at the scene's start so that playback has the music;
the bpy module has no audio, so there the report says so and the song's path is kept
in the scene (the panel's Music > File). The add-on is the installed onbeat extension
when there is one, else the repository's addon/ folder. On failure: a message on stderr
and exit status 1.
"""

import argparse
import importlib
import importlib.util
import json
import os
import sys
import tempfile
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]


class BatchError(Exception):
    pass


def parse_args(argv):
    p = argparse.ArgumentParser(prog="onbeat_batch.py", description=__doc__.split("\n\n")[0])
    src = p.add_mutually_exclusive_group(required=True)
    src.add_argument("--source", metavar="OBJ[:ACTION]", help="source armature in the open .blend")
    src.add_argument("--source-bvh", metavar="PATH", help="source motion as a BVH file")
    src.add_argument("--music", metavar="SONG", help="beats from a sound file (WAV, FLAC, OGG)")
    src.add_argument("--bpm", type=float, help="beats from an exact grid at this tempo")
    src.add_argument("--beats-file", metavar="PATH", help="beat times, one per line, seconds")
    tgt = p.add_mutually_exclusive_group(required=True)
    tgt.add_argument("--target", metavar="OBJ[:ACTION]", help="target armature in the open .blend")
    tgt.add_argument("--target-bvh", metavar="PATH", help="target motion as a BVH file")
    p.add_argument(
        "--blend", metavar="SCENE.blend", help="open this .blend first (with the bpy module)"
    )
    p.add_argument(
        "--source-fps", type=float, help="true frame rate of the source BVH (headers lie)"
    )
    p.add_argument("--target-fps", type=float, help="true frame rate of the target BVH")
    p.add_argument(
        "--scene-fps", type=int, help="scene frame rate for BVH input (default: the source's)"
    )
    p.add_argument("--source-range", metavar="START:END", help="scene frames of the source to use")
    p.add_argument("--target-range", metavar="START:END", help="scene frames of the target to use")
    p.add_argument(
        "--dance-music",
        metavar="SONG",
        help="the music the source dance was danced to (starting with the scene): its beats "
        "decide level and phase, and the report's music_check has the dance's own beats "
        "against them",
    )
    p.add_argument(
        "--offset", type=float, default=0.0, help="time of the --bpm grid's first beat, seconds"
    )
    p.add_argument("--beat-every", type=int, default=1, help="use every Nth beat (2: half tempo)")
    p.add_argument("--nudge", type=float, default=0.0, help="shift every beat by S seconds")
    # Options left out take the core's defaults (the add-on's Settings, read from
    # onbeat_native.defaults()): no default is written twice.
    p.add_argument("--method", choices=["warp", "gpdm"], help="re-timing method (default warp)")
    p.add_argument(
        "--interpolation",
        choices=["steady", "linear", "cubic", "quintic"],
        help="the warp's time map between matched points (default steady)",
    )
    p.add_argument("--preset", choices=["walk", "run", "dance"], help="motion type (default walk)")
    p.add_argument("--weights", metavar="A1,A2,A3", help="feature weights instead of a preset")
    p.add_argument("--window", type=int, help="ST-PCA window in analysis frames")
    p.add_argument("--fps", type=float, help="analysis rate (default 30)")
    p.add_argument(
        "--length",
        metavar="source|target|scene|FRAMES",
        help="length of the new action: the whole source (default; a short target is "
        "continued), the target's own, up to the scene's end, or this many frames",
    )
    p.add_argument(
        "--match-cost",
        choices=["pace", "distance"],
        help="pace (default): keep the playback speed within --min-speed..--max-speed; "
        "distance: the paper's nearest-beat cost",
    )
    p.add_argument("--min-speed", type=float, help="slowest playback speed (default 0.67)")
    p.add_argument("--max-speed", type=float, help="fastest playback speed (default 1.5)")
    p.add_argument(
        "--continue-with",
        choices=["loop", "dynamics"],
        help="how a short target goes on past its end: loop (default: a cyclic one looped, "
        "a non-cyclic one's last pose held) or dynamics (its GPDM's mean dynamics)",
    )
    p.add_argument("--tempo-range", metavar="MIN:MAX", help="tempo range of the source in BPM")
    p.add_argument(
        "--extend-beats", action="store_true", help="extend the beats by the period when short"
    )
    p.add_argument("--seed", type=int, help="seed of the GPDM sampler (default 0)")
    p.add_argument("--output-name", default="", help="name of the new action")
    p.add_argument(
        "--markers",
        choices=["beats", "hits", "none"],
        default="beats",
        help="timeline markers: beats and hits (b1.., h1..), hits only, or none",
    )
    p.add_argument("--no-markers", action="store_true", help="the same as --markers none")
    p.add_argument(
        "--keys",
        choices=["retime", "bake"],
        default="retime",
        help="retime the original keys (mocap is baked), or bake a key on every frame",
    )
    p.add_argument(
        "--result",
        choices=["action", "nla"],
        default="action",
        help="the new action as the target's action, or on an NLA strip above the original",
    )
    p.add_argument(
        "--rerun",
        choices=["replace", "keep"],
        default="replace",
        help="replace the previous result of the same action, or keep it",
    )
    p.add_argument("--out", required=True, metavar="RESULT.blend", help="where to save the scene")
    p.add_argument("--export-bvh", metavar="OUT.bvh", help="also export the re-timed target as BVH")
    p.add_argument("--report", metavar="REPORT.json", help="write the run's report as JSON")
    return p.parse_args(argv)


def script_argv():
    """Arguments for us: after ``--`` under Blender, else the command line's."""
    if "--" in sys.argv:
        return sys.argv[sys.argv.index("--") + 1 :]
    return sys.argv[1:]


def load_addon():
    """The installed onbeat extension, or the repository's add-on; registered."""
    import bpy

    module = None
    for name in ("bl_ext.user_default.onbeat", "bl_ext.blender_org.onbeat"):
        try:
            module = importlib.import_module(name)
            break
        except ImportError:
            continue
    if module is None:
        if "onbeat_addon" in sys.modules:
            module = sys.modules["onbeat_addon"]
        else:
            addon = REPO / "addon"
            spec = importlib.util.spec_from_file_location(
                "onbeat_addon", addon / "__init__.py", submodule_search_locations=[str(addon)]
            )
            module = importlib.util.module_from_spec(spec)
            sys.modules["onbeat_addon"] = module
            spec.loader.exec_module(module)
    if not hasattr(bpy.types.Scene, "onbeat"):
        module.register()
    return module


def _range(text, what):
    try:
        a, b = text.split(":")
        return int(a), int(b)
    except ValueError:
        raise BatchError(f"--{what}-range must be START:END (two integers), not '{text}'") from None


def _floats(text, sep, n, what):
    try:
        vals = [float(v) for v in text.split(sep)]
    except ValueError:
        vals = []
    if len(vals) != n:
        raise BatchError(f"--{what} takes {n} numbers separated by '{sep}', not '{text}'")
    return vals


def bvh_frame_time(path):
    if not Path(path).is_file():
        raise BatchError(f"{path}: no such file")
    with open(path, encoding="utf-8", errors="replace") as f:
        for line in f:
            if line.strip().lower().startswith("frame time:"):
                try:
                    return float(line.split(":", 1)[1])
                except ValueError:
                    break
    raise BatchError(f"{path}: no valid 'Frame Time:' line: not a BVH file?")


def import_bvh(path, fps, tmpdir):
    """Imports a BVH through Blender's importer, keys mapped onto the scene's rate from the
    file's frame time or from ``fps`` when the header is wrong. Returns the armature."""
    import bpy

    path = Path(path)
    if not path.is_file():
        raise BatchError(f"{path}: no such file")
    bvh_frame_time(path)
    if fps is not None:
        if not fps > 0:
            raise BatchError(f"{path}: frame rate must be positive, not {fps}")
        text = path.read_text(encoding="utf-8", errors="replace").splitlines(keepends=True)
        text = [
            f"Frame Time: {1.0 / fps:.10f}\n"
            if ln.strip().lower().startswith("frame time:")
            else ln
            for ln in text
        ]
        path = Path(tmpdir) / path.name
        path.write_text("".join(text), encoding="utf-8")
    before = set(bpy.data.objects)
    try:
        result = bpy.ops.import_anim.bvh(
            filepath=str(path), use_fps_scale=True, update_scene_fps=False
        )
    except RuntimeError as exc:
        raise BatchError(f"{path}: Blender's BVH importer failed: {exc}") from None
    new = [o for o in bpy.data.objects if o not in before and o.type == "ARMATURE"]
    if result != {"FINISHED"} or not new:
        raise BatchError(f"{path}: Blender's BVH importer made no armature")
    return new[0]


def find_object(spec, role):
    import bpy

    name, _, action = spec.partition(":")
    obj = bpy.data.objects.get(name)
    if obj is None:
        raise BatchError(f"--{role}: no object '{name}' in the scene")
    act = None
    if action:
        act = bpy.data.actions.get(action)
        if act is None:
            raise BatchError(f"--{role}: no action '{action}'")
    return obj, act


def export_bvh(obj, action, path, frame_range):
    import bpy

    for o in bpy.context.view_layer.objects:
        o.select_set(False)
    obj.select_set(True)
    bpy.context.view_layer.objects.active = obj
    result = bpy.ops.export_anim.bvh(
        filepath=str(path), frame_start=frame_range[0], frame_end=frame_range[1]
    )
    if result != {"FINISHED"}:
        raise BatchError(f"{path}: Blender's BVH exporter failed")


def core_options(args):
    """The options given on the command line; the others are left to the add-on's
    Settings, whose defaults are the core's."""
    given = {
        "method": args.method,
        "interpolation": args.interpolation,
        "preset": "custom" if args.weights else args.preset,
        "fps": args.fps,
        "seed": args.seed,
        "length": _length(args.length) if args.length else None,
        "match_cost": args.match_cost,
        "min_speed": args.min_speed,
        "max_speed": args.max_speed,
        "continue_with": args.continue_with,
    }
    return {k: v for k, v in given.items() if v is not None}


def _length(text):
    """--length: source, target, scene, or a whole number of frames."""
    t = text.strip().lower()
    if t in ("source", "target", "scene"):
        return t
    try:
        frames = int(t)
    except ValueError:
        raise BatchError(
            f"--length '{text}': expected source, target, scene or a number of frames"
        ) from None
    if frames < 2:
        raise BatchError(f"--length {frames}: at least 2 frames are needed")
    return frames


def beats_settings(args):
    """The job's "Beats From" settings for the source options."""
    edit = {"beat_every": args.beat_every, "nudge": args.nudge}
    if args.music:
        path = Path(args.music)
        if not path.is_file():
            raise BatchError(f"{path}: no such file")
        return {
            "beats_from": "music",
            "music_from": "file",
            "music_file": str(path.resolve()),
            **edit,
        }
    if args.beats_file:
        path = Path(args.beats_file)
        if not path.is_file():
            raise BatchError(f"{path}: no such file")
        return {"beats_from": "beats_file", "beats_file": str(path.resolve()), **edit}
    if args.bpm is not None:
        return {"beats_from": "bpm", "bpm": args.bpm, "bpm_offset": args.offset, **edit}
    if args.dance_music:
        path = Path(args.dance_music)
        if not path.is_file():
            raise BatchError(f"{path}: no such file")
        return {
            "beats_from": "dance",
            "dance_music": True,
            "music_from": "file",
            "music_file": str(path.resolve()),
            **edit,
        }
    return {"beats_from": "dance", **edit}


def put_music(scene, addon, song):
    """The song as a sound strip at the scene's start (a real Blender), else its path kept
    in the scene's onbeat settings (the bpy module has no audio). Returns what was done."""
    path = str(Path(song).resolve())
    p = scene.onbeat
    p.beats_from, p.music_from, p.music_file = "MUSIC", "FILE", path
    try:
        strip = addon.compat.new_sound_strip(scene, Path(path).stem, path, scene.frame_start)
    except (RuntimeError, AttributeError) as exc:
        return {
            "path": path,
            "sound_strip": None,
            "note": f"no sound strip made ({' '.join(str(exc).split())}); "
            "the song's path is kept in the scene",
        }
    p.music_from, p.sound_strip = "STRIP", strip.name
    return {"path": path, "sound_strip": strip.name}


def run(argv):
    args = parse_args(argv)
    import bpy  # first: it makes Blender's own modules importable

    # isort: split
    import addon_utils

    if args.blend:
        if not Path(args.blend).is_file():
            raise BatchError(f"{args.blend}: no such file")
        try:
            bpy.ops.wm.open_mainfile(filepath=str(Path(args.blend).resolve()))
        except RuntimeError as exc:
            raise BatchError(f"{args.blend}: Blender could not open it: {exc}") from None
    elif args.target_bvh and not args.source:
        # An empty scene, keeping the preferences: read_factory_settings() would turn
        # the installed extension (and its native wheel) off.
        bpy.ops.wm.read_homefile(use_empty=True)
    addon_utils.enable("io_anim_bvh", default_set=True)
    addon = load_addon()
    scene = bpy.context.scene
    with tempfile.TemporaryDirectory() as tmp:
        if args.source_bvh:
            fps = args.source_fps or 1.0 / bvh_frame_time(args.source_bvh)
            scene.render.fps = args.scene_fps or max(1, int(round(fps)))
            scene.render.fps_base = 1.0
            source, source_action = import_bvh(args.source_bvh, args.source_fps, tmp), None
        elif args.source:
            source, source_action = find_object(args.source, "source")
        else:
            source, source_action = None, None
            if args.target_bvh and not args.blend:
                fps = args.target_fps or 1.0 / bvh_frame_time(args.target_bvh)
                scene.render.fps = args.scene_fps or max(1, int(round(fps)))
                scene.render.fps_base = 1.0
        if args.target_bvh:
            target, target_action = import_bvh(args.target_bvh, args.target_fps, tmp), None
        else:
            target, target_action = find_object(args.target, "target")

    if args.dance_music and not (args.source or args.source_bvh):
        raise BatchError("--dance-music is the music of a dance: give --source or --source-bvh")
    beats = beats_settings(args)
    song = args.music or args.dance_music
    music = put_music(scene, addon, song) if song else None
    if args.dance_music:
        # The saved scene's panel shows the dance with its music.
        scene.onbeat.beats_from, scene.onbeat.dance_music = "DANCE", True
    if source is not None and source.type != "ARMATURE":
        raise BatchError(f"'{source.name}' is a {source.type.lower()}, not an armature")
    if target.type != "ARMATURE":
        raise BatchError(f"'{target.name}' is a {target.type.lower()}, not an armature")
    settings = addon.job.Settings(
        **beats,
        source_object=source,
        source_action=source_action,
        source_range=_range(args.source_range, "source") if args.source_range else None,
        target_object=target,
        target_action=target_action,
        target_range=_range(args.target_range, "target") if args.target_range else None,
        **core_options(args),
        weights=_floats(args.weights, ",", 3, "weights") if args.weights else None,
        window=args.window,
        tempo_range=_floats(args.tempo_range, ":", 2, "tempo-range") if args.tempo_range else None,
        extend_beats=args.extend_beats,
        output_name=args.output_name,
        markers="none" if args.no_markers else args.markers,
        keys=args.keys,
        result=args.result,
        rerun=args.rerun,
    )
    try:
        run = addon.job.TransferJob(scene, settings).run()
    except addon.job.OnbeatUserError as exc:
        raise BatchError(str(exc)) from None
    report = run.report
    if music is not None:
        report["music"] = music
        if music["sound_strip"] is None:
            print(f"onbeat: {music['note']}")
    print(
        f"onbeat: new action '{run.action.name}' on '{target.name}': "
        f"{report['output_frames']} frames, "
        f"{len(report['matches'])} feature points on {len(report['beats'])} beats "
        f"(read {run.timings['read']:.3f} s, rust {run.timings['rust']:.3f} s, "
        f"write {run.timings['write']:.3f} s)"
    )
    level = addon.results.level_summary(report, with_score=True)
    if level:
        print(f"onbeat: {report.get('tempo_bpm') or 0:.0f} BPM, beat level by {level}")
        nxt, (lo, hi) = addon.results.next_level(report)
        if nxt:
            print(f"onbeat: to take the {nxt} instead: --tempo-range {lo:.0f}:{hi:.0f}")
    out = Path(args.out).resolve()
    out.parent.mkdir(parents=True, exist_ok=True)
    if args.export_bvh:
        bvh = Path(args.export_bvh).resolve()
        bvh.parent.mkdir(parents=True, exist_ok=True)
        export_bvh(target, run.action, bvh, report["output_range"])
        report["export_bvh"] = str(bvh)
    scene.frame_start, scene.frame_end = report["output_range"]
    bpy.ops.wm.save_as_mainfile(filepath=str(out))
    report["blend"] = str(out)
    if args.report:
        rp = Path(args.report).resolve()
        rp.parent.mkdir(parents=True, exist_ok=True)
        rp.write_text(json.dumps(report, indent=1))
    return 0


def main():
    try:
        code = run(script_argv())
    except BatchError as exc:
        print(f"onbeat: error: {exc}", file=sys.stderr)
        code = 1
    except SystemExit as exc:  # argparse
        code = exc.code if isinstance(exc.code, int) else 1
    except Exception:  # a bug: show it, and fail
        import traceback

        traceback.print_exc()
        print("onbeat: error: internal error (traceback above)", file=sys.stderr)
        code = 1
    sys.stdout.flush()
    sys.stderr.flush()
    # The bpy module can crash while the interpreter shuts down (a known bug of some
    # versions): leave now, with our own status, once everything is written.
    os._exit(code)


if __name__ == "__main__":
    main()
