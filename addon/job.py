"""One retiming run: read both armatures from Blender, call the native core, write the
result as a NEW action. Shared by the operator (modal or not) and the headless batch.

The run is a generator of progress fractions (:meth:`TransferJob.steps`), so the modal
operator advances it between UI events and can cancel it; :meth:`TransferJob.run` drives
it to the end in one go (``execute()``, batch). Nothing is created in ``bpy.data`` until
the native core has succeeded, and a failure while writing removes what was written:
a failed run leaves no new data behind.
"""

import time

import bpy
import numpy as np
from mathutils import Vector

from . import blender_io, compat
from .rig import RigTree

MARKER_PREFIX = "onbeat "

#: The report of the operator's last successful run (scripts and tests read it; it is
#: not saved in the .blend).
LAST_REPORT = {}


class OnbeatUserError(Exception):
    """A problem the user can fix; its message is shown as is."""


def native():
    """The native module, or a clear error when the wheel is not installed."""
    try:
        import onbeat_native
    except ImportError as exc:  # pragma: no cover - depends on the installation
        raise OnbeatUserError(
            "onbeat's native module (onbeat_native) is not installed: install the onbeat "
            f"extension with its wheel ({exc})"
        ) from exc
    return onbeat_native


class Settings:
    """Plain settings of a run (the panel's PropertyGroup and the batch's options both
    become one of these)."""

    def __init__(self, **kw):
        self.source_object = kw.pop("source_object")
        self.source_action = kw.pop("source_action", None)
        self.source_range = kw.pop("source_range", None)
        self.target_object = kw.pop("target_object")
        self.target_action = kw.pop("target_action", None)
        self.target_range = kw.pop("target_range", None)
        self.method = kw.pop("method", "warp")
        self.interpolation = kw.pop("interpolation", "steady")
        self.preset = kw.pop("preset", "walk")
        self.weights = kw.pop("weights", None)
        self.window = kw.pop("window", None)
        self.fps = kw.pop("fps", 30.0)
        self.tempo_range = kw.pop("tempo_range", None)
        self.extend_beats = kw.pop("extend_beats", False)
        self.seed = kw.pop("seed", 0)
        self.output_name = kw.pop("output_name", "")
        self.add_markers = kw.pop("add_markers", True)
        if kw:
            raise TypeError(f"unknown settings: {', '.join(sorted(kw))}")

    @classmethod
    def from_props(cls, p):
        """From the Scene's :class:`~.props.OnbeatSettings`."""
        return cls(
            source_object=p.source_object,
            source_action=p.source_action,
            source_range=(p.source_start, p.source_end) if p.use_source_range else None,
            target_object=p.target_object,
            target_action=p.target_action,
            target_range=(p.target_start, p.target_end) if p.use_target_range else None,
            method=p.method.lower(),
            interpolation=p.interpolation.lower(),
            preset=p.preset.lower(),
            weights=tuple(p.weights) if p.preset == "CUSTOM" else None,
            window=p.window if p.window > 0 else None,
            fps=p.analysis_fps,
            tempo_range=(p.tempo_min, p.tempo_max) if p.use_tempo_range else None,
            extend_beats=p.extend_beats,
            seed=p.seed,
            output_name=p.output_name,
            add_markers=p.add_markers,
        )


def missing(settings):
    """Why the settings cannot run, or None. Used by poll() and before every run."""
    s = settings
    for role, obj in (("source", s.source_object), ("target", s.target_object)):
        if obj is None:
            return f"choose a {role} armature"
        if obj.type != "ARMATURE":
            return f"the {role} '{obj.name}' is a {obj.type.lower()}, not an armature"
        if not obj.data.bones:
            return f"the {role} armature '{obj.name}' has no bones"
        action = _action_of(obj, getattr(s, f"{role}_action"))
        if action is None:
            return f"the {role} '{obj.name}' has no action: assign one or choose it"
        if not compat.action_fcurves(action, obj):
            return f"the {role} action '{action.name}' has no animation for '{obj.name}'"
    if s.source_object == s.target_object and _action_of(
        s.source_object, s.source_action
    ) == _action_of(s.target_object, s.target_action):
        return "source and target are the same action"
    return None


#: Custom property on a result action: the name of the action it was made from.
ORIGINAL_KEY = "onbeat_original"


def _action_of(obj, action):
    """The chosen action, else the object's current one; when that is itself an onbeat
    result, the original it was made from (running twice must not re-time a re-timing)."""
    if action is not None:
        return action
    current = obj.animation_data.action if obj.animation_data else None
    if current is not None and ORIGINAL_KEY in current:
        original = bpy.data.actions.get(current[ORIGINAL_KEY])
        if original is not None:
            return original
    return current


def _frames(action, frame_range, what):
    if frame_range is None:
        start, end = action.frame_range
        start, end = int(round(start)), int(round(end))
    else:
        start, end = int(frame_range[0]), int(frame_range[1])
    if end <= start:
        raise OnbeatUserError(f"the {what} frame range {start}..{end} is empty")
    return list(range(start, end + 1))


def _up_in_armature(obj):
    """The armature-space axis nearest to world up (Z): the up of the motion handed to
    Rust (a Mixamo FBX armature is rotated 90 degrees, so its up is Y)."""
    up = obj.matrix_world.to_3x3().inverted_safe() @ Vector((0.0, 0.0, 1.0))
    return "xyz"[int(np.argmax(np.abs(np.asarray(up))))]


class TransferJob:
    """A retiming run on a scene. After :meth:`run` (or exhausting :meth:`steps`):
    ``action`` (the new action, assigned to the target), ``report`` (a JSON-ready dict)
    and ``timings`` (seconds reading from Blender, in Rust, writing keys)."""

    def __init__(self, scene, settings):
        why = missing(settings)
        if why:
            raise OnbeatUserError(why)
        self.scene = scene
        self.s = settings
        self.fps = scene.render.fps / scene.render.fps_base
        self.source_action = _action_of(settings.source_object, settings.source_action)
        self.target_action = _action_of(settings.target_object, settings.target_action)
        self.source_frames = _frames(self.source_action, settings.source_range, "source")
        self.target_frames = _frames(self.target_action, settings.target_range, "target")
        self.action = None
        self.report = None
        self.timings = {"read": 0.0, "rust": 0.0, "write": 0.0}
        self._samplers = []
        self._writer = None

    def run(self):
        for _ in self.steps():
            pass
        return self

    def cancel(self):
        for sampler in self._samplers:
            sampler.close()
        if self._writer is not None:
            obj = self.s.target_object
            if obj.animation_data is not None and obj.animation_data.action == self._writer.action:
                compat.assign_action(obj, self.target_action)
            self._writer.discard()
            self._writer = None
            self.action = None

    def steps(self):
        s = self.s
        src_obj, tgt_obj = s.source_object, s.target_object
        src_bones, src_root = blender_io.analysis_bones(src_obj)
        tgt_bones, tgt_root = blender_io.analysis_bones(tgt_obj)
        # The source only feeds the analysis: read it at the analysis rate when the scene's
        # rate is a whole multiple of it (the same frames the resampling would pick), half
        # the frame evaluations of a 60 fps scene.
        ratio = self.fps / s.fps
        step = int(round(ratio)) if ratio >= 2 and abs(ratio - round(ratio)) < 1e-9 else 1
        src = blender_io.Track(src_obj, self.source_action, self.source_frames[::step], src_bones)
        tgt = blender_io.Track(tgt_obj, self.target_action, self.target_frames, tgt_bones)
        if src_obj == tgt_obj:
            self._samplers = [
                blender_io.FrameSampler(self.scene, [src]),
                blender_io.FrameSampler(self.scene, [tgt]),
            ]
        else:
            self._samplers = [blender_io.FrameSampler(self.scene, [src, tgt])]
        total = sum(len(smp.frames) for smp in self._samplers)
        done = 0
        for sampler in self._samplers:
            while not sampler.done:
                t0 = time.perf_counter()
                sampler.step(64)
                self.timings["read"] += time.perf_counter() - t0
                yield 0.6 * (done + sampler.read) / total
            done += len(sampler.frames)
        nat = native()
        t0 = time.perf_counter()
        tree = RigTree(tgt_obj)
        try:
            rotations, translations = tree.motion_channels(nat, tgt.basis)
        except nat.OnbeatError as exc:
            raise OnbeatUserError(f"{tgt_obj.name}: {exc}") from exc
        self.timings["read"] += time.perf_counter() - t0
        yield 0.65

        t0 = time.perf_counter()
        try:
            out = nat.transfer(
                src.positions,
                tgt.positions,
                rotations,
                translations,
                source_fps=self.fps / step,
                target_fps=self.fps,
                source_root=src_root,
                target_root=tgt_root,
                source_names=[src_obj.pose.bones[i].name for i in src_bones],
                target_names=[tgt_obj.pose.bones[i].name for i in tgt_bones],
                up="z",
                joint_names=tree.names,
                parents=tree.parents,
                offsets=tree.offsets,
                motion_up=_up_in_armature(tgt_obj),
                method=s.method,
                interpolation=s.interpolation,
                preset=s.preset,
                weights=s.weights,
                window=s.window,
                fps=s.fps,
                output_fps=self.fps,
                tempo_range=s.tempo_range,
                extend_beats=s.extend_beats,
                seed=s.seed,
            )
        except nat.OnbeatError as exc:
            raise OnbeatUserError(str(exc)) from exc
        self.timings["rust"] = time.perf_counter() - t0
        yield 0.8

        t0 = time.perf_counter()
        q_basis, loc = tree.basis_channels(nat, out["rotations"], out["translations"])
        out_start = self.source_frames[0]
        frames = out_start + np.arange(out["output_frames"])
        keyed = blender_io.keyed_bones(tgt_obj, self.target_action)
        resample = self._resample_others(out, keyed)
        name = s.output_name or f"{self.target_action.name}.onbeat"
        try:
            self._writer = blender_io.write_action(
                tgt_obj, name, tree, frames, q_basis, loc, keyed, resample
            )
            self._writer.action[ORIGINAL_KEY] = self.target_action.name
            self._writer.assign()
            self.action = self._writer.action
            if s.add_markers:
                self._markers(out)
            # Nothing can fail past this point: the original stays alive with a fake user
            # even when the new action replaces it on the object.
            self.target_action.use_fake_user = True
        except Exception:
            self.cancel()
            raise
        self._writer = None
        self.timings["write"] = time.perf_counter() - t0
        self.report = self._report(out, frames)
        yield 1.0

    def _resample_others(self, out, keyed):
        """Other F-curves of the target (scale, custom properties...) follow the same time
        map: each output frame takes the original's value at its mapped target time."""
        times = out.get("target_times")
        if times is None:
            return []
        tgt_frames = self.target_frames[0] + np.asarray(times) * self.fps
        others = []
        for fc in compat.action_fcurves(self.target_action, self.s.target_object):
            path = fc.data_path
            if path.startswith('pose.bones["'):
                name, _, prop = path[len('pose.bones["') :].partition('"].')
                if name in keyed and prop in blender_io.TRANSFORM_PROPS and prop != "scale":
                    continue
            others.append((fc, np.array([fc.evaluate(f) for f in tgt_frames])))
        return others

    def _scene_frame(self, analysis_frame):
        return int(round(self.source_frames[0] + analysis_frame * self.fps / self.s.fps))

    def _markers(self, out):
        markers = self.scene.timeline_markers
        for m in [m for m in markers if m.name.startswith(MARKER_PREFIX)]:
            markers.remove(m)
        hits = {beat: point for point, beat in out["matches"]}
        for k, beat in enumerate(out["beats"]):
            label = f"hit {k}" if beat in hits else f"beat {k}"
            markers.new(MARKER_PREFIX + label, frame=self._scene_frame(beat))

    def _report(self, out, frames):
        return {
            "source": {
                "object": self.s.source_object.name,
                "action": self.source_action.name,
                "frames": [self.source_frames[0], self.source_frames[-1]],
            },
            "target": {
                "object": self.s.target_object.name,
                "action": self.target_action.name,
                "frames": [self.target_frames[0], self.target_frames[-1]],
            },
            "action": self.action.name,
            "scene_fps": self.fps,
            "fps": out["fps"],
            "method": self.s.method,
            "interpolation": self.s.interpolation,
            "beats": list(out["beats"]),
            "beat_frames": [self._scene_frame(b) for b in out["beats"]],
            "period": out["period"],
            "afpr": out["afpr"],
            "feature_points": list(out["feature_points"]),
            "matches": [list(m) for m in out["matches"]],
            "output_frames": int(out["output_frames"]),
            "output_fps": out["output_fps"],
            "output_range": [int(frames[0]), int(frames[-1])],
            "timings": {
                **{f"{k}_s": v for k, v in self.timings.items()},
                "rust_stages": out.get("seconds", {}),
            },
            "rhythm_curve": np.asarray(out["rhythm_curve"]).tolist(),
            "candidates": list(out.get("candidates", [])),
            "feature_curve": np.asarray(out["feature_curve"]).tolist(),
            "variance": None
            if out.get("variance") is None
            else np.asarray(out["variance"]).tolist(),
            "target_times": np.asarray(out["target_times"]).tolist(),
        }
