"""The operator ``anim.onbeat_transfer``: re-time the target's action onto the source's
beats, as a NEW action.

``execute()`` does the whole run synchronously (scripts, headless, batch). ``invoke()`` in
the UI runs it modally, a chunk of frames per timer tick, with progress on the cursor and
in the status bar, and Esc to cancel (a cancelled run leaves nothing behind). Meanwhile
only looking around gets through (no undo, no edits, no second run).
"""

import traceback

import bpy

from . import job


def _settings(context):
    return job.Settings.from_props(context.scene.onbeat)


def _status(context, fraction):
    """The run's progress in the status bar (None: back to the usual hints)."""
    if context.workspace is not None:
        text = None if fraction is None else f"onbeat: {100 * fraction:.0f}% (Esc to cancel)"
        context.workspace.status_text_set(text)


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


class ANIM_OT_onbeat_transfer(bpy.types.Operator):
    """Re-time the target's action so that its key moments land on the source's beats"""

    bl_idname = "anim.onbeat_transfer"
    bl_label = "Retime to Beats"
    bl_options = {"REGISTER", "UNDO"}

    @classmethod
    def poll(cls, context):
        if _running is not None:
            cls.poll_message_set("A run is in progress (Esc cancels it)")
            return False
        if getattr(context.scene, "onbeat", None) is None:
            cls.poll_message_set("onbeat's settings are not registered")
            return False
        why = job.missing(_settings(context))
        if why:
            cls.poll_message_set(why[0].upper() + why[1:])
            return False
        return True

    def _finish(self, run):
        t = run.timings
        self.report(
            {"INFO"},
            f"onbeat: new action '{run.action.name}' on '{run.s.target_object.name}' "
            f"({run.report['output_frames']} frames, "
            f"{len(run.report['matches'])} feature points on beats; "
            f"read {t['read']:.2f} s, rust {t['rust']:.2f} s, write {t['write']:.2f} s)",
        )
        job.LAST_REPORT.clear()
        job.LAST_REPORT.update(run.report)
        return {"FINISHED"}

    def execute(self, context):
        run = None
        try:
            run = job.TransferJob(context.scene, _settings(context))
            run.run()
        except job.OnbeatUserError as exc:
            self.report({"ERROR"}, f"onbeat: {exc}")
            return {"CANCELLED"}
        except Exception as exc:  # a bug: report it, leave nothing behind
            traceback.print_exc()
            if run is not None:
                run.cancel()
            self.report({"ERROR"}, f"onbeat: internal error ({type(exc).__name__}: {exc})")
            return {"CANCELLED"}
        return self._finish(run)

    def invoke(self, context, event):
        global _running
        if context.window is None or bpy.app.background:
            return self.execute(context)
        try:
            self._run = job.TransferJob(context.scene, _settings(context))
        except job.OnbeatUserError as exc:
            self.report({"ERROR"}, f"onbeat: {exc}")
            return {"CANCELLED"}
        self._steps = self._run.steps()
        wm = context.window_manager
        wm.progress_begin(0, 100)
        _status(context, 0.0)
        self._timer = wm.event_timer_add(0.01, window=context.window)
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
            return self._finish(self._run)
        except job.OnbeatUserError as exc:
            self._abort(context)
            self.report({"ERROR"}, f"onbeat: {exc}")
            return {"CANCELLED"}
        except Exception as exc:  # a bug: report it, leave nothing behind
            traceback.print_exc()
            self._abort(context)
            self.report({"ERROR"}, f"onbeat: internal error ({type(exc).__name__}: {exc})")
            return {"CANCELLED"}
        context.window_manager.progress_update(int(100 * fraction))
        _status(context, fraction)
        return {"RUNNING_MODAL"}


classes = (ANIM_OT_onbeat_transfer,)


def register():
    for c in classes:
        bpy.utils.register_class(c)


def unregister():
    for c in reversed(classes):
        bpy.utils.unregister_class(c)
