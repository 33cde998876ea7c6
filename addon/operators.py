"""The operators: ``anim.onbeat_transfer`` (re-time the target's action onto the source's
beats, as a NEW action) and the Result panel's buttons.

``anim.onbeat_transfer`` carries the run's settings as its own properties
(:func:`props.run_options`), filled from the panel on invoke, so that F9 / Adjust Last
Operation can change a run and see it again. ``execute()`` does the whole run
synchronously (scripts, headless, batch, the redo panel). ``invoke()`` in the UI runs it
modally: frames are read a chunk per timer tick (the scene restored between chunks, so
nothing visibly scrubs), the native work runs on a worker thread with its progress in the
status bar, and Esc cancels at any point (a cancelled run leaves nothing behind).
Meanwhile only looking around gets through (no undo, no edits, no second run).
"""

import traceback

import bpy
from bpy.props import StringProperty

from . import job, messages, props, results


def _status(context, fraction, stage=""):
    """The run's progress in the status bar (None: back to the usual hints)."""
    if context.workspace is not None:
        text = (
            None
            if fraction is None
            else f"onbeat: {100 * fraction:.0f}% {stage} (Esc to cancel)".replace("  ", " ")
        )
        context.workspace.status_text_set(text)


def _redraw(context):
    """Every area again: the panel's button and result must not wait for a mouse move."""
    screens = {w.screen for w in context.window_manager.windows}
    if context.screen is not None:
        screens.add(context.screen)
    for screen in screens:
        for area in screen.areas:
            area.tag_redraw()


#: Events a modal run lets through: looking around only. Everything else (keys, clicks,
#: Ctrl+Z...) is swallowed while the run holds references into the scene: an undo or a
#: second run in the middle would pull the data from under it.
_VIEW_EVENTS = {
    "MOUSEMOVE",
    "INBETWEEN_MOUSEMOVE",
    "MIDDLEMOUSE",
    "WHEELUPMOUSE",
    "WHEELDOWNMOUSE",
    "TRACKPADPAN",
    "TRACKPADZOOM",
    "MOUSEROTATE",
    "MOUSESMARTZOOM",
    "NDOF_MOTION",
    "WINDOW_DEACTIVATE",
}

#: The modal run in progress, if any (one at a time).
_running = None

#: The names of the objects and actions a run uses (an operator cannot point at data).
_NAMES = ("source_object", "source_action", "target_object", "target_action")


class ANIM_OT_onbeat_transfer(bpy.types.Operator):
    """Re-time the target's action so that its key moments land on the source's beats"""

    bl_idname = "anim.onbeat_transfer"
    bl_label = "Retime to Beats"
    bl_options = {"REGISTER", "UNDO"}

    __annotations__ = {
        **props.run_options(),
        **{
            f"{n}_name": StringProperty(name=n.replace("_", " ").title(), options={"HIDDEN"})
            for n in _NAMES
        },
    }

    @classmethod
    def poll(cls, context):
        if _running is not None:
            cls.poll_message_set("A run is in progress (Esc cancels it)")
            return False
        if getattr(context.scene, "onbeat", None) is None:
            cls.poll_message_set("onbeat's settings are not registered")
            return False
        why = job.missing(job.Settings.from_props(context.scene.onbeat), context.scene)
        if why:
            cls.poll_message_set(why[0].upper() + why[1:])
            return False
        return True

    def _fill_from_scene(self, context):
        """Options not given to the call come from the panel (a script calling the
        operator, or invoke); those given (the redo panel's) stay."""
        p = context.scene.onbeat
        for name in props.RUN_OPTION_NAMES:
            if not self.properties.is_property_set(name):
                setattr(self, name, getattr(p, name))
        for n in _NAMES:
            if not self.properties.is_property_set(f"{n}_name"):
                data = getattr(p, n)
                setattr(self, f"{n}_name", data.name if data is not None else "")

    def _settings(self):
        def get(n, coll):
            name = getattr(self, f"{n}_name")
            return coll.get(name) if name else None

        objs, acts = bpy.data.objects, bpy.data.actions
        return job.Settings.from_props(
            self,
            source_object=get("source_object", objs),
            source_action=get("source_action", acts),
            target_object=get("target_object", objs),
            target_action=get("target_action", acts),
        )

    def draw(self, context):
        """The redo panel: the settings a run can be adjusted by."""
        from . import ui

        ui.draw_run_options(self.layout, self, context.scene)

    def _fail(self, exc, run):
        fps = run.fps if run is not None else None
        short, detail = messages.explain(str(exc), self.analysis_fps, fps)
        self.report({"INFO"}, f"onbeat: {detail}")
        self.report({"ERROR"}, f"onbeat: {short}")
        return {"CANCELLED"}

    def _finish(self, context, run):
        t = run.timings
        report = run.report
        self.report(
            {"INFO"},
            f"onbeat: read {t['read']:.2f} s, native {t['rust']:.2f} s, "
            f"write {t['write']:.2f} s; {report['output_frames']} frames, "
            f"markers {', '.join(report['markers']) or 'none'}",
        )
        self.report({"INFO"}, messages.success(report))
        job.LAST_REPORT.clear()
        job.LAST_REPORT.update(report)
        return {"FINISHED"}

    def execute(self, context):
        self._fill_from_scene(context)
        run = None
        try:
            run = job.TransferJob(context.scene, self._settings())
            run.run()
        except job.OnbeatUserError as exc:
            if run is not None:
                run.cancel()
            return self._fail(exc, run)
        except Exception as exc:  # a bug: report it, leave nothing behind
            traceback.print_exc()
            if run is not None:
                run.cancel()
            self.report({"ERROR"}, f"onbeat: internal error ({type(exc).__name__}: {exc})")
            return {"CANCELLED"}
        return self._finish(context, run)

    def invoke(self, context, event):
        global _running
        self._fill_from_scene(context)
        if context.window is None or bpy.app.background:
            return self.execute(context)
        try:
            self._run = job.TransferJob(context.scene, self._settings())
        except job.OnbeatUserError as exc:
            return self._fail(exc, None)
        self._run.blocking = False
        self._steps = self._run.steps()
        wm = context.window_manager
        wm.progress_begin(0, 100)
        _status(context, 0.0, "reading")
        self._timer = wm.event_timer_add(0.02, window=context.window)
        wm.modal_handler_add(self)
        _running = self
        return {"RUNNING_MODAL"}

    def _end(self, context):
        global _running
        _running = None
        wm = context.window_manager
        if self._timer is not None:
            wm.event_timer_remove(self._timer)
            self._timer = None
        wm.progress_end()
        _status(context, None)
        _redraw(context)

    def _abort(self, context):
        """Undo the run and end it; the end happens even when undoing fails."""
        try:
            self._run.cancel()
        except Exception:  # the data may be gone already (a file loaded meanwhile)
            traceback.print_exc()
        finally:
            self._end(context)

    def cancel(self, context):
        """Blender removing the run without an event (a file loaded, the window closed)."""
        self._abort(context)

    def modal(self, context, event):
        if event.type == "ESC":
            self._abort(context)
            self.report({"WARNING"}, "onbeat: cancelled; nothing was changed")
            return {"CANCELLED"}
        if event.type != "TIMER":
            if event.type.startswith("TIMER"):  # other timers: reports, playback...
                return {"PASS_THROUGH"}
            if event.type in _VIEW_EVENTS and not (event.ctrl or event.alt or event.oskey):
                return {"PASS_THROUGH"}
            return {"RUNNING_MODAL"}
        try:
            fraction = next(self._steps)
        except StopIteration:
            self._end(context)
            return self._finish(context, self._run)
        except job.OnbeatUserError as exc:
            self._abort(context)
            return self._fail(exc, self._run)
        except Exception as exc:  # a bug: report it, leave nothing behind
            traceback.print_exc()
            self._abort(context)
            self.report({"ERROR"}, f"onbeat: internal error ({type(exc).__name__}: {exc})")
            return {"CANCELLED"}
        context.window_manager.progress_update(int(100 * fraction))
        _status(context, fraction, self._run.stage)
        return {"RUNNING_MODAL"}


class ANIM_OT_onbeat_clear_markers(bpy.types.Operator):
    """Remove the timeline markers onbeat made (and only those)"""

    bl_idname = "anim.onbeat_clear_markers"
    bl_label = "Clear Markers"
    bl_options = {"REGISTER", "UNDO"}

    def execute(self, context):
        n = results.clear_markers(context.scene)
        self.report({"INFO"}, f"onbeat: {n} markers removed")
        return {"FINISHED"}


class ANIM_OT_onbeat_show(bpy.types.Operator):
    """Make the last run's result (or its original) the target's action"""

    bl_idname = "anim.onbeat_show"
    bl_label = "Show Result"
    bl_options = {"REGISTER", "UNDO"}

    original: bpy.props.BoolProperty(name="Original", description="Show the original instead")

    @classmethod
    def poll(cls, context):
        p = getattr(context.scene, "onbeat", None)
        if p is None or p.result_object is None or p.result_action is None:
            cls.poll_message_set("No run yet")
            return False
        return True

    def execute(self, context):
        p = context.scene.onbeat
        action = p.result_original if self.original else p.result_action
        if action is None:
            self.report({"ERROR"}, "onbeat: that action is gone")
            return {"CANCELLED"}
        from . import compat

        compat.assign_action(p.result_object, action)
        return {"FINISHED"}


class ANIM_OT_onbeat_use_level(bpy.types.Operator):
    """Set the Tempo Range to the last run's next beat level (half, double, 3/2...), so
    that the next Retime to Beats takes it instead"""

    bl_idname = "anim.onbeat_use_level"
    bl_label = "Use Next Beat Level"
    bl_options = {"REGISTER", "UNDO"}

    @classmethod
    def poll(cls, context):
        p = getattr(context.scene, "onbeat", None)
        if p is None or not p.result_next_level:
            cls.poll_message_set("The last run found no other beat level")
            return False
        return True

    def execute(self, context):
        p = context.scene.onbeat
        p.use_tempo_range = True
        p.tempo_min, p.tempo_max = p.result_next_min, p.result_next_max
        self.report(
            {"INFO"},
            f"onbeat: Tempo Range {p.tempo_min:.0f}-{p.tempo_max:.0f} BPM "
            f"({p.result_next_level}); Retime to Beats to use it",
        )
        return {"FINISHED"}


classes = (
    ANIM_OT_onbeat_transfer,
    ANIM_OT_onbeat_clear_markers,
    ANIM_OT_onbeat_show,
    ANIM_OT_onbeat_use_level,
)


register, unregister = bpy.utils.register_classes_factory(classes)
