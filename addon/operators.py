"""The operator ``anim.onbeat_transfer``: re-time the target's action onto the source's
beats, as a NEW action.

``execute()`` does the whole run synchronously (scripts, headless, batch). ``invoke()`` in
the UI runs it modally, a chunk of frames per timer tick, with progress on the cursor and
Esc to cancel (a cancelled run leaves nothing behind).
"""

import traceback

import bpy

from . import job


def _settings(context):
    return job.Settings.from_props(context.scene.onbeat)


class ANIM_OT_onbeat_transfer(bpy.types.Operator):
    """Re-time the target's action so that its key moments land on the source's beats"""

    bl_idname = "anim.onbeat_transfer"
    bl_label = "Retime to Beats"
    bl_options = {"REGISTER", "UNDO"}

    @classmethod
    def poll(cls, context):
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
        self._timer = wm.event_timer_add(0.01, window=context.window)
        wm.modal_handler_add(self)
        return {"RUNNING_MODAL"}

    def _end(self, context):
        wm = context.window_manager
        wm.event_timer_remove(self._timer)
        wm.progress_end()

    def modal(self, context, event):
        if event.type == "ESC":
            self._run.cancel()
            self._end(context)
            self.report({"WARNING"}, "onbeat: cancelled; nothing was changed")
            return {"CANCELLED"}
        if event.type != "TIMER":
            return {"PASS_THROUGH"}
        try:
            fraction = next(self._steps)
        except StopIteration:
            self._end(context)
            return self._finish(self._run)
        except job.OnbeatUserError as exc:
            self._run.cancel()
            self._end(context)
            self.report({"ERROR"}, f"onbeat: {exc}")
            return {"CANCELLED"}
        except Exception as exc:  # a bug: report it, leave nothing behind
            traceback.print_exc()
            self._run.cancel()
            self._end(context)
            self.report({"ERROR"}, f"onbeat: internal error ({type(exc).__name__}: {exc})")
            return {"CANCELLED"}
        context.window_manager.progress_update(int(100 * fraction))
        return {"RUNNING_MODAL"}


classes = (ANIM_OT_onbeat_transfer,)


def register():
    for c in classes:
        bpy.utils.register_class(c)


def unregister():
    for c in reversed(classes):
        bpy.utils.unregister_class(c)
