"""The modal run of ``anim.onbeat_transfer`` in a real Blender window (not pytest).

Run by scripts/test-window as

  blender --factory-startup --enable-event-simulate --python tests/window/modal_run.py

under Xvfb. Blender runs its normal window loop; a ``bpy.app.timers`` callback drives
the scenario one step per call:

  A. the operator invoked with INVOKE_DEFAULT in the 3D View, advancing on its own timer
     events until it finishes: a new action assigned to the target;
  B. the scene reset, the operator invoked again and a real Esc key event sent with
     ``Window.event_simulate`` while the frames are still being read: the operator
     returns CANCELLED and the scene is as before (same data-blocks, markers, assigned
     actions, current frame);
  C. input held back during a run; E. Esc during the GPDM's native work;
  F. the beats of a sound strip in the sequencer (the music path, which the PyPI bpy
     4.2 cannot run: it has no audio), with a screenshot of the panel after it;
  D. a file loaded mid-run.

The operator's invoke() and modal() and the job's progress generator are wrapped (before
registering) only to record what happened: every event modal() saw, what it returned,
the progress fractions. The verdict goes to $ONBEAT_WINDOW_OUT/result.json (default
/tmp/onbeat-window) with screenshots of the window mid-run; exit status 0 when all
checks hold, 1 otherwise.
"""

import importlib.util
import json
import os
import shutil
import subprocess
import sys
import time
import traceback
from pathlib import Path

import addon_utils
import bpy

ROOT = Path(__file__).resolve().parents[2]
#: The development data: $ONBEAT_DATA if set (scripts/test-window passes it), else
#: ../shared/data beside the repository.
CMU = Path(os.environ.get("ONBEAT_DATA") or ROOT.parent / "shared" / "data").resolve() / "cmu"
ADDON = ROOT / "addon"
OUT = Path(os.environ.get("ONBEAT_WINDOW_OUT", "/tmp/onbeat-window"))
SOURCE = os.environ.get("ONBEAT_WINDOW_SOURCE", "60_10_scaled.bvh")
TARGET = os.environ.get("ONBEAT_WINDOW_TARGET", "131_01.bvh")
TIMEOUT_S = float(os.environ.get("ONBEAT_WINDOW_TIMEOUT", "240"))
#: The stages the GPDM method reports while it works on the worker thread.
GPDM_STAGES = ("GPDM training", "GPDM sampling")

RESULT = {"blender": bpy.app.version_string, "python": sys.version.split()[0], "checks": []}
#: What the instrumented operator and job did: per run, events and progress.
LOG = {"invoke": [], "modal": [], "progress": [], "cancel": [], "seen": []}


def log(msg):
    print(f"modal_run: {msg}", flush=True)


def check(name, ok, detail=""):
    RESULT["checks"].append({"check": name, "ok": bool(ok), "detail": str(detail)})
    log(f"{'ok  ' if ok else 'FAIL'} {name}{': ' + str(detail) if detail else ''}")


# -- the add-on, instrumented --------------------------------------------------------------


def load_addon():
    """addon/ as the package ``onbeat_addon`` (as tests/conftest.py does), with invoke(),
    modal() and TransferJob.steps() wrapped to record what they do."""
    spec = importlib.util.spec_from_file_location(
        "onbeat_addon", ADDON / "__init__.py", submodule_search_locations=[str(ADDON)]
    )
    module = importlib.util.module_from_spec(spec)
    sys.modules["onbeat_addon"] = module
    spec.loader.exec_module(module)

    job = module.job
    steps = job.TransferJob.steps

    def recorded_steps(self):
        for fraction in steps(self):
            LOG["progress"].append(fraction)
            yield fraction

    job.TransferJob.steps = recorded_steps

    cls = module.operators.ANIM_OT_onbeat_transfer
    invoke, modal = cls.invoke, cls.modal

    def recorded_invoke(self, context, event):
        result = invoke(self, context, event)
        LOG["invoke"].append({"result": sorted(result), "window": context.window is not None})
        return result

    def recorded_modal(self, context, event):
        rec = {"event": event.type, "value": event.value}  # read before the run may end
        p = context.scene.onbeat
        tgt = p.target_object
        # What the window shows between ticks: the frame and the target's action.
        LOG["seen"].append(
            (
                context.scene.frame_current,
                tgt.animation_data.action.name
                if tgt is not None and tgt.animation_data and tgt.animation_data.action
                else None,
            )
        )
        run = getattr(self, "_run", None)
        rec["stage"] = getattr(run, "stage", None)
        rec["progress_before"] = LOG["progress"][-1] if LOG["progress"] else None
        result = modal(self, context, event)
        rec["result"] = sorted(result)
        LOG["modal"].append(rec)
        return result

    cancel = getattr(cls, "cancel", None)

    def recorded_cancel(self, context):
        LOG["cancel"].append(LOG["progress"][-1] if LOG["progress"] else None)
        if cancel is not None:
            cancel(self, context)

    cls.invoke, cls.modal, cls.cancel = recorded_invoke, recorded_modal, recorded_cancel
    module.register()
    return module


# -- scene helpers -------------------------------------------------------------------------


def override():
    """Context of the 3D View's main region in the (only) window."""
    window = bpy.context.window_manager.windows[0]
    area = next(a for a in window.screen.areas if a.type == "VIEW_3D")
    region = next(r for r in area.regions if r.type == "WINDOW")
    return {"window": window, "screen": window.screen, "area": area, "region": region}


def import_bvh(name, fps_scale):
    scene = bpy.context.scene
    with bpy.context.temp_override(**override()):
        bpy.ops.import_anim.bvh(filepath=str(CMU / name), use_fps_scale=fps_scale)
    obj = bpy.context.view_layer.objects.active
    log(
        f"imported {name}: {obj.name}, action {obj.animation_data.action.name}, "
        f"frames {tuple(obj.animation_data.action.frame_range)} at {scene.render.fps} fps"
    )
    return obj


def data_snapshot():
    """Names of every data-block, per bpy.data collection."""
    snap = {}
    for attr in dir(bpy.data):
        coll = getattr(bpy.data, attr, None)
        if isinstance(coll, bpy.types.bpy_prop_collection) and attr != "window_managers":
            try:
                snap[attr] = sorted(x.name for x in coll)
            except (AttributeError, TypeError):
                pass
    return snap


def scene_state(scene, src, tgt):
    return {
        "data": data_snapshot(),
        "markers": sorted((m.name, m.frame) for m in scene.timeline_markers),
        "frame": scene.frame_current,
        "source_action": src.animation_data.action.name,
        "target_action": tgt.animation_data.action.name,
        "selected": sorted(o.name for o in scene.objects if o.select_get()),
    }


def screenshot(name):
    """The X server's picture of the window (xwd): Blender's own screen.screenshot reads
    the GPU front buffer, which is black with llvmpipe under Xvfb."""
    path = OUT / name
    display = os.environ.get("DISPLAY", "")
    if shutil.which("xwd") and shutil.which("xwdtopnm") and shutil.which("pnmtopng"):
        cmd = f"xwd -root -silent -display '{display}' | xwdtopnm -quiet | pnmtopng > '{path}'"
        subprocess.run(cmd, shell=True, check=True)
    else:
        with bpy.context.temp_override(**override()):
            bpy.ops.screen.screenshot(filepath=str(path), check_existing=False)
    RESULT.setdefault("screenshots", []).append(str(path))
    log(f"screenshot {path}")


def sidebar():
    """The 3D View's sidebar region (where an animator meets the panel)."""
    return next(r for r in override()["area"].regions if r.type == "UI")


def open_sidebar():
    """The 3D View's sidebar open on the onbeat tab. The tab can be chosen only once the
    region has drawn (its categories are made while drawing), hence the yield."""
    ov = override()
    ov["area"].spaces.active.show_region_ui = True
    ov["area"].tag_redraw()
    yield 0.5
    sidebar().active_panel_category = "onbeat"
    ov["area"].tag_redraw()
    yield 0.5
    check(
        "the 3D View sidebar shows the onbeat tab",
        sidebar().active_panel_category == "onbeat",
        sidebar().active_panel_category,
    )


def region_pixels(path, region):
    """The region's pixels in a screenshot of the whole (full-screen) window, as a
    flat list of RGBA floats (Blender's image rows run bottom-up, as region.y does)."""
    import numpy as np

    img = bpy.data.images.load(str(path), check_existing=False)
    try:
        w, h = img.size
        px = np.empty(w * h * 4, dtype=np.float32)
        img.pixels.foreach_get(px)
        px = px.reshape(h, w, 4)
        return px[region.y : region.y + region.height, region.x : region.x + region.width]
    finally:
        bpy.data.images.remove(img)


def panel_screenshot(name):
    """The panel as the user sees it in the 3D View's sidebar, then the same sidebar after
    the mouse passed over it and left: the two must match (but for the few pixels of a
    hover highlight), or the panel was waiting for
    a mouse move to show what changed (a button left grey, a missing Last Run panel)."""
    import numpy as np

    window = override()["window"]
    ui, view = sidebar(), override()["region"]
    yield 0.6
    screenshot(name)
    # Over the sidebar's left margin (no button there to light up), then away.
    window.event_simulate(type="MOUSEMOVE", value="NOTHING", x=ui.x + 4, y=ui.y + ui.height // 2)
    yield 0.3
    window.event_simulate(
        type="MOUSEMOVE", value="NOTHING", x=view.x + view.width // 3, y=view.y + view.height // 2
    )
    yield 0.6
    screenshot("moved_" + name)
    a, b = region_pixels(OUT / name, ui), region_pixels(OUT / ("moved_" + name), ui)
    # Strong changes only: the sidebar is see-through over the 3D View, whose redraws
    # shift the pixels behind it by up to ~0.08; text or a panel coming or going moves
    # them by far more than 0.2 (a missing Last Run panel: ~2 % of the sidebar).
    changed = float(np.mean(np.any(np.abs(a - b) > 0.2, axis=-1))) if a.shape == b.shape else 1
    check(
        f"{name}: the sidebar needs no mouse move to be up to date",
        changed < 0.002,
        f"{100 * changed:.2f} % of its pixels change when the mouse passes",
    )
    if changed < 0.002:
        os.remove(OUT / ("moved_" + name))


def markers_screenshot(name, scene, names_whole=True):
    """The markers as a Timeline across the main area shows them over the scene's range
    (Home), and (``names_whole``) whether each name in view is drawn whole. Blender
    (anim_markers.cc, draw_marker_name) draws a marker's name between its icon and the
    next marker's, 0.6 icon widths from each, and cuts what does not fit: what made the
    old "onbeat beat 12" labels read "onb". The last one runs to the edge."""
    import blf

    ov = override()
    area = ov["area"]
    area.ui_type = "TIMELINE"  # the big area, so that the screenshot shows the markers
    space = area.spaces.active
    shown = space.show_region_channels, space.show_region_ui
    space.show_region_channels = space.show_region_ui = False
    area.tag_redraw()
    yield 0.5
    region = next(r for r in area.regions if r.type == "WINDOW")
    with bpy.context.temp_override(window=ov["window"], area=area, region=region):
        bpy.ops.action.view_all()
    area.tag_redraw()
    yield 0.6
    screenshot(name)
    scale = bpy.context.preferences.system.ui_scale
    blf.size(0, bpy.context.preferences.ui_styles[0].widget.points * scale)
    margin = 2 * 0.6 * 16 * scale  # UI_ICON_SIZE * 0.6 on each side
    marks = sorted(
        (m for m in scene.timeline_markers if scene.frame_start <= m.frame <= scene.frame_end),
        key=lambda m: m.frame,
    )
    xs = [region.view2d.view_to_region(m.frame, 0, clip=False)[0] for m in marks]
    cut = [
        m.name
        for m, x, nxt in zip(marks, xs, xs[1:] + [float("inf")], strict=True)
        if blf.dimensions(0, m.name)[0] > nxt - x - margin
    ]
    gap = min((b - a for a, b in zip(xs[:-1], xs[1:], strict=True)), default=0)
    detail = f"{len(marks)} markers over {region.width} px, {gap:.0f} px apart at least"
    if names_whole:
        check(
            f"{name}: every marker's name in view is drawn whole",
            marks and not cut,
            f"{detail}; cut: {cut}",
        )
    else:
        log(f"{name}: {detail}; {len(cut)} names cut")
    space.show_region_channels, space.show_region_ui = shown
    area.ui_type = "VIEW_3D"
    area.tag_redraw()
    yield 0.3


def invoke():
    """The operator as the button runs it: INVOKE_DEFAULT in the 3D View."""
    n = len(LOG["modal"])
    with bpy.context.temp_override(**override()):
        result = bpy.ops.anim.onbeat_transfer("INVOKE_DEFAULT")
    return result, n


def ended(n, index=False):
    """The modal() record that ended the run started when LOG['modal'] had n entries (or
    its index), None while running."""
    for k in range(n, len(LOG["modal"])):
        if not {"RUNNING_MODAL", "PASS_THROUGH"} & set(LOG["modal"][k]["result"]):
            return k if index else LOG["modal"][k]
    return None


# -- the scenario --------------------------------------------------------------------------


#: The song of run F: the core's synthesized 4/4 song, its beats at 0.5 + k * 60 / BPM s.
SONG_BPM, SONG_SECONDS, STRIP_FRAME = 100.0, 16.0, 10


def music_run(module, scene, tgt, original):
    """F: the beats of a sound strip in the sequencer. A real Blender has Audaspace (the
    bpy module of 4.2 from PyPI cannot make sound strips): the strip's sound is decoded
    by the core, the beats are placed from the strip's first frame on, and the panel
    shows the music settings and the music's tempo in Last Run."""
    import onbeat_native

    song = OUT / "song.wav"
    onbeat_native.sample("song", str(song), bpm=SONG_BPM, seconds=SONG_SECONDS)
    truth = [0.5 + k * 60.0 / SONG_BPM for k in range(int((SONG_SECONDS - 0.5) * SONG_BPM / 60))]
    strip = module.compat.new_sound_strip(scene, "song", str(song), STRIP_FRAME)
    p = scene.onbeat
    p.beats_from, p.music_from = "MUSIC", "STRIP"
    tgt.animation_data.action = original
    LOG["progress"].clear()
    result, n = invoke()
    check("F: invoke returns RUNNING_MODAL", result == {"RUNNING_MODAL"}, sorted(result))
    t0 = time.monotonic()
    while ended(n) is None and time.monotonic() - t0 < TIMEOUT_S:
        yield 0.05
    end = ended(n)
    check("F: the music run ended with FINISHED", end and end["result"] == ["FINISHED"], end)
    report = dict(module.job.LAST_REPORT)
    source = report.get("source") or {}
    check(
        "F: the beats are the strip's music",
        report.get("kind") == "music" and source.get("strip") == strip.name,
        (report.get("kind"), source.get("strip")),
    )
    check(
        "F: the output starts at the strip's first frame",
        (report.get("output_range") or [None])[0] == STRIP_FRAME,
        report.get("output_range"),
    )
    times, frames = report.get("beat_times", []), report.get("beat_frames", [])
    fps = scene.render.fps / scene.render.fps_base
    check(
        "F: each beat marker at the strip's start + beat time",
        times
        and len(times) == len(frames)
        and all(abs(f - (STRIP_FRAME + t * fps)) <= 1 for t, f in zip(times, frames, strict=True)),
        list(zip(times[:3], frames[:3], strict=False)),
    )
    shown = [b for b in truth if b <= times[-1] + 0.07] if times else truth
    hit = [b for b in shown if any(abs(b - t) <= 0.07 for t in times)]
    check(
        "F: the song's beats found (within 70 ms)",
        len(shown) >= 8 and len(hit) >= 0.95 * len(shown),
        f"{len(hit)} of {len(shown)}, tempo {report.get('tempo_bpm')}",
    )
    RESULT["run_f"] = {"beats": len(times), "tempo_bpm": report.get("tempo_bpm"), "end": end}
    yield from panel_screenshot("panel_music.png")
    # Back to the dance's beats, without the strip and the run's action and markers.
    tgt.animation_data.action = original
    action = bpy.data.actions.get(report.get("action") or "")
    if action is not None:
        bpy.data.actions.remove(action)
    module.results.clear_markers(scene)
    p.result_action = None
    scene.sequence_editor_clear()
    p.beats_from = "DANCE"
    yield 0.2


def scenario():
    """A generator: each ``yield`` hands control back to Blender's window loop for the
    given seconds (timer events, redraws, the operator's modal steps happen meanwhile)."""
    OUT.mkdir(parents=True, exist_ok=True)
    yield 0.5  # let the window draw once
    addon_utils.enable("io_anim_bvh", default_set=True)
    module = load_addon()
    import onbeat_native

    RESULT["onbeat_native"] = onbeat_native.__file__
    RESULT["gpu"] = __import__("gpu").platform.renderer_get()
    scene = bpy.context.scene
    scene.render.fps, scene.render.fps_base = 60, 1.0
    src = import_bvh(SOURCE, fps_scale=False)  # 60 fps data, the header says 120
    tgt = import_bvh(TARGET, fps_scale=True)
    original = tgt.animation_data.action
    p = scene.onbeat
    p.source_object, p.target_object = src, tgt
    scene.frame_set(17)
    yield from open_sidebar()
    # What choosing the rigs in the panel does: an undo step (the redo below goes back to it).
    bpy.ops.ed.undo_push(message="onbeat settings")
    yield from panel_screenshot("panel_before.png")

    # A: a complete modal run.
    before = scene_state(scene, src, tgt)
    LOG["progress"].clear()
    LOG["seen"].clear()
    result, n = invoke()
    check("A: invoke returns RUNNING_MODAL", result == {"RUNNING_MODAL"}, sorted(result))
    t0, shot = time.monotonic(), False
    while ended(n) is None and time.monotonic() - t0 < TIMEOUT_S:
        if not shot and LOG["progress"] and 0.1 < LOG["progress"][-1] < 0.6:
            screenshot("run_a_progress.png")
            shot = True
        yield 0.05
    end = ended(n)
    elapsed = time.monotonic() - t0
    ticks = [r for r in LOG["modal"][n:] if r["event"] == "TIMER"]
    progress = list(LOG["progress"])
    RESULT["run_a"] = {
        "seconds": round(elapsed, 2),
        "timer_ticks": len(ticks),
        "events": sorted({r["event"] for r in LOG["modal"][n:]}),
        "progress": [round(f, 3) for f in progress],
        "end": end,
    }
    check("A: modal() ended with FINISHED", end and end["result"] == ["FINISHED"], end)
    check("A: ran over several timer ticks", len(ticks) >= 3, f"{len(ticks)} ticks")
    seen = LOG["seen"][:-1]  # the last tick writes the result
    check(
        "A: no frame or action change visible during the run",
        seen and all(s == (17, original.name) for s in seen),
        sorted(set(map(tuple, seen))),
    )
    check(
        "A: progress rises from 0 to 1",
        progress and progress == sorted(progress) and 0 < progress[0] < 1 and progress[-1] == 1,
        [round(f, 3) for f in progress],
    )
    report = dict(module.job.LAST_REPORT)
    after = scene_state(scene, src, tgt)
    new = sorted(set(after["data"]["actions"]) - set(before["data"]["actions"]))
    check("A: exactly one new action", len(new) == 1, new)
    check(
        "A: the new action is assigned to the target",
        new and after["target_action"] == new[0] == report.get("action"),
        after["target_action"],
    )
    check("A: the original is kept", original.name in bpy.data.actions and original.use_fake_user)
    check(
        "A: beat markers added",
        len(report.get("beats", [])) > 0
        and {m[0] for m in after["markers"]} == set(report["markers"])
        and len(report["markers"]) == len(report["beats"]),
        len(after["markers"]),
    )
    check("A: current frame restored", scene.frame_current == 17, scene.frame_current)
    last_run = bpy.types.DOPESHEET_PT_onbeat_last_run
    check(
        "A: the Last Run panel has the new action",
        scene.onbeat.result_action is not None
        and scene.onbeat.result_action.name == report.get("action")
        and last_run.poll(bpy.context),
        scene.onbeat.result_action and scene.onbeat.result_action.name,
    )
    yield from panel_screenshot("panel_after.png")  # the status bar and the panel after the run
    frames = (scene.frame_start, scene.frame_end)
    scene.frame_start, scene.frame_end = (int(f) for f in scene.onbeat.result_action.frame_range)
    # The whole song (20 s, 31 beats in 1057 px: 3-character names do not fit between
    # markers 34 px apart, as any Blender marker name would not), then 16 beats, the
    # range an animator works in, where every name must read whole.
    yield from markers_screenshot("markers_whole_clip.png", scene, names_whole=False)
    marks = sorted(m.frame for m in scene.timeline_markers)
    scene.frame_start, scene.frame_end = marks[0], marks[min(15, len(marks) - 1)]
    yield from markers_screenshot("markers_16_beats.png", scene)
    scene.frame_start, scene.frame_end = frames

    # Redo (F9, Adjust Last Operation): the last operator's properties changed and the
    # operation redone (ed.undo_redo, what the redo panel does) gives another result.
    wm = bpy.context.window_manager
    last = wm.operators[-1] if len(wm.operators) else None
    check(
        "A: the last operator is ours with its settings",
        last is not None and last.bl_idname == "ANIM_OT_onbeat_transfer",
        last and last.bl_idname,
    )
    if last is not None:
        last.properties.interpolation = "LINEAR"
        names = (src.name, tgt.name, original.name)
        with bpy.context.temp_override(**override()):
            redo = bpy.ops.ed.undo_redo()
        yield 0.5
        # Undo reloads the data: every Python reference to it is new.
        scene = bpy.context.scene
        p = scene.onbeat
        src, tgt = bpy.data.objects[names[0]], bpy.data.objects[names[1]]
        original = bpy.data.actions[names[2]]
        report2 = dict(module.job.LAST_REPORT)
        check(
            "A: redo with another time map re-ran with it",
            redo == {"FINISHED"}
            and report2.get("interpolation") == "linear"
            and report2.get("target_times") != report.get("target_times"),
            (sorted(redo), report2.get("interpolation")),
        )
        results = [a.name for a in bpy.data.actions if "onbeat_original" in a]
        check("A: redo replaced the result (one result)", len(results) == 1, results)
        new = results

    # Back to the scene as before A: the original assigned, A's action and markers gone.
    tgt.animation_data.action = original
    bpy.data.actions.remove(bpy.data.actions[new[0]])
    module.results.clear_markers(scene)
    p.result_action = None
    scene.frame_set(23)
    yield 0.2

    # B: Esc while the frames are being read.
    before = scene_state(scene, src, tgt)
    LOG["progress"].clear()
    result, n = invoke()
    check("B: invoke returns RUNNING_MODAL", result == {"RUNNING_MODAL"}, sorted(result))
    t0, sent = time.monotonic(), None
    while ended(n) is None and time.monotonic() - t0 < TIMEOUT_S:
        ticks = [r for r in LOG["modal"][n:] if r["event"] == "TIMER"]
        if sent is None and len(ticks) >= 3 and LOG["progress"] and LOG["progress"][-1] < 0.5:
            screenshot("run_b_before_esc.png")
            sent = LOG["progress"][-1]
            log(f"sending Esc at progress {sent:.3f} after {len(ticks)} timer ticks")
            bpy.context.window_manager.windows[0].event_simulate(type="ESC", value="PRESS")
        yield 0.02
    end = ended(n)
    progress = list(LOG["progress"])
    RESULT["run_b"] = {
        "seconds": round(time.monotonic() - t0, 2),
        "esc_sent_at_progress": sent,
        "progress": [round(f, 3) for f in progress],
        "end": end,
    }
    check("B: Esc was sent mid-run", sent is not None and 0 < sent < 1, sent)
    check(
        "B: modal() got the Esc press and returned CANCELLED",
        end
        and end["event"] == "ESC"
        and end["value"] == "PRESS"
        and end["result"] == ["CANCELLED"],
        end,
    )
    check(
        "B: the job was in progress when Esc arrived",
        end and end["progress_before"] is not None and 0 < end["progress_before"] < 1,
        end and end["progress_before"],
    )
    check("B: the job stopped (no progress after Esc)", progress and progress[-1] < 1, progress)
    yield 0.5  # a few more timer periods: a leftover timer or handler would show here
    after = scene_state(scene, src, tgt)
    last = ended(n, index=True)
    check(
        "B: no modal() calls after the cancel",
        last is not None and len(LOG["modal"]) == last + 1,
        f"{len(LOG['modal']) - 1 - last if last is not None else '?'} later calls",
    )
    for key in ("markers", "frame", "source_action", "target_action"):
        check(f"B: {key} as before", after[key] == before[key], f"{before[key]} -> {after[key]}")
    diff = {
        k: (sorted(set(before["data"].get(k, [])) ^ set(v)))
        for k, v in after["data"].items()
        if before["data"].get(k) != v
    }
    check("B: no data-block added or removed", not diff, diff)
    check("B: the original action is assigned", tgt.animation_data.action == original)
    screenshot("run_b_cancelled.png")

    # C: input during a run is held back: Ctrl+Z, a click in the viewport (would deselect),
    # a second run (would read the first one's half-assigned actions).
    bpy.ops.ed.undo_push(message="before C")  # a step that Ctrl+Z would go back from
    before = scene_state(scene, src, tgt)
    LOG["progress"].clear()
    result, n = invoke()
    check("C: invoke returns RUNNING_MODAL", result == {"RUNNING_MODAL"}, sorted(result))
    t0, second = time.monotonic(), None
    while ended(n) is None and time.monotonic() - t0 < TIMEOUT_S:
        ticks = [r for r in LOG["modal"][n:] if r["event"] == "TIMER"]
        if second is None and len(ticks) >= 3 and LOG["progress"][-1] < 0.5:
            log(f"sending Ctrl+Z and a click, invoking again at {LOG['progress'][-1]:.3f}")
            window = bpy.context.window_manager.windows[0]
            for kind, ctrl in (("Z", True), ("LEFTMOUSE", False)):
                for value in ("PRESS", "RELEASE"):
                    window.event_simulate(type=kind, value=value, ctrl=ctrl, x=300, y=250)
            try:
                second = sorted(invoke()[0])
            except RuntimeError as exc:
                second = f"refused: {exc}"
        yield 0.02
    end = ended(n)
    held = [r for r in LOG["modal"][n:] if r["event"] in ("Z", "LEFTMOUSE")]
    RESULT["run_c"] = {"second_invoke": second, "held": held, "end": end}
    check("C: Ctrl+Z and the click reached modal()", len(held) == 4, held)
    check(
        "C: ... and were held back (RUNNING_MODAL)",
        held and all(r["result"] == ["RUNNING_MODAL"] for r in held),
        [r["result"] for r in held],
    )
    check("C: a second run is refused", str(second).startswith("refused"), second)
    check("C: the run finished", end and end["result"] == ["FINISHED"], end)
    alive = src.name in bpy.data.objects and tgt.name in bpy.data.objects
    check("C: source and target still there (no undo)", alive)
    after = scene_state(scene, src, tgt)
    new = sorted(set(after["data"]["actions"]) - set(before["data"]["actions"]))
    check("C: exactly one new action", len(new) == 1, new)
    for key in ("frame", "selected", "source_action"):
        check(f"C: {key} as before", after[key] == before[key], f"{before[key]} -> {after[key]}")

    # E: Esc in the middle of the native work (the GPDM on the worker thread: its training,
    # then its segment sampling, which takes most of the time since training is capped at
    # 200 frames). At a 60 fps analysis rate there are twice the frames to sample.
    p.method = "GPDM"
    p.analysis_fps = 60.0
    actions_before = sorted(a.name for a in bpy.data.actions)
    LOG["progress"].clear()
    result, n = invoke()
    check("E: invoke returns RUNNING_MODAL", result == {"RUNNING_MODAL"}, sorted(result))
    t0, sent, t_sent = time.monotonic(), None, None
    while ended(n) is None and time.monotonic() - t0 < TIMEOUT_S:
        recs = LOG["modal"][n:]
        training = [r for r in recs if r.get("stage") in GPDM_STAGES]
        if (
            sent is None
            and len(training) >= 3
            and LOG["progress"][-1] > training[0]["progress_before"]
        ):
            screenshot("run_e_gpdm.png")
            sent = LOG["progress"][-1]
            t_sent = time.monotonic()
            log(f"sending Esc during {training[-1]['stage']} at {sent:.3f}")
            bpy.context.window_manager.windows[0].event_simulate(type="ESC", value="PRESS")
        yield 0.02
    end = ended(n)
    training = [r for r in LOG["modal"][n:] if r.get("stage") in GPDM_STAGES]
    fr = [r["progress_before"] for r in training]
    RESULT["run_e"] = {"esc_at": sent, "training_ticks": len(training), "progress": fr[:50]}
    check(
        "E: progress advanced during the GPDM's work (timer ticks while the worker runs)",
        len(training) >= 3 and fr[-1] > fr[0],
        f"{len(training)} ticks, {fr[:1]}..{fr[-1:]}",
    )
    check(
        "E: Esc mid-computation cancelled the run",
        end and end["event"] == "ESC" and end["result"] == ["CANCELLED"] and 0.32 < sent < 0.9,
        (end, sent),
    )
    check(
        "E: ... promptly (worker stopped)",
        t_sent is not None and time.monotonic() - t_sent < 5.0,
        None if t_sent is None else round(time.monotonic() - t_sent, 2),
    )
    check(
        "E: nothing left behind",
        sorted(a.name for a in bpy.data.actions) == actions_before,
        "",
    )
    p.method = "WARP"
    p.analysis_fps = 30.0

    yield from music_run(module, scene, tgt, original)

    # D: a file loaded in the middle of a run: Blender drops the run through cancel().
    LOG["progress"].clear()
    result, n = invoke()
    check("D: invoke returns RUNNING_MODAL", result == {"RUNNING_MODAL"}, sorted(result))
    t0 = time.monotonic()
    while len(LOG["progress"]) < 3 and time.monotonic() - t0 < TIMEOUT_S:
        yield 0.02
    log(f"loading the empty startup file at {LOG['progress'][-1]:.3f}")
    with bpy.context.temp_override(window=bpy.context.window_manager.windows[0]):
        bpy.ops.wm.read_homefile(use_empty=True)
    calls = len(LOG["modal"])
    yield 0.5
    check("D: cancel() was called", len(LOG["cancel"]) == 1, LOG["cancel"])
    check("D: no modal() calls after the load", len(LOG["modal"]) == calls, "")
    check("D: the run is over", getattr(module.operators, "_running", None) is None)
    why = module.job.missing(module.job.Settings.from_props(bpy.context.scene.onbeat))
    check("D: the new scene is refused only for its missing armatures", "armature" in why, why)
    screenshot("run_d_loaded.png")


# -- the driver ----------------------------------------------------------------------------

_STEPS = None
_T0 = time.monotonic()


def finish(code):
    RESULT["modal_log"] = LOG["modal"]
    RESULT["ok"] = code == 0
    RESULT["seconds"] = round(time.monotonic() - _T0, 2)
    (OUT / "result.json").write_text(json.dumps(RESULT, indent=1, default=str))
    failed = [c["check"] for c in RESULT["checks"] if not c["ok"]]
    log(f"{len(RESULT['checks'])} checks, {len(failed)} failed; {OUT / 'result.json'}")
    sys.stdout.flush()
    sys.stderr.flush()
    os._exit(code)


def tick():
    global _STEPS
    try:
        if _STEPS is None:
            _STEPS = scenario()
        return next(_STEPS)
    except StopIteration:
        ok = RESULT["checks"] and all(c["ok"] for c in RESULT["checks"])
        finish(0 if ok else 1)
    except Exception:
        traceback.print_exc()
        RESULT["error"] = traceback.format_exc()
        finish(1)
    return None


if bpy.app.background:
    print("modal_run: needs a window (run without -b, under Xvfb)", file=sys.stderr)
    sys.exit(2)
bpy.context.preferences.view.show_splash = False  # no splash popup over the window
bpy.app.timers.register(tick, first_interval=1.0, persistent=True)
