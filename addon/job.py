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

from . import beat_source, blender_io, compat, results
from .core_defaults import DEFAULTS
from .native_call import NativeCall
from .results import ORIGINAL_KEY
from .rig import RigTree
from .run_report import run_report

#: The report of the operator's last successful run (scripts and tests read it; it is
#: not saved in the .blend).
LAST_REPORT = {}


#: Settings passed to the native ``transfer`` as they are, under the same names.
NATIVE_SETTINGS = (
    "method",
    "interpolation",
    "preset",
    "weights",
    "window",
    "fps",
    "tempo_range",
    "extend_beats",
    "seed",
    "match_cost",
    "min_speed",
    "max_speed",
    "continue_with",
)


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
    """Plain settings of a run: what the work needs, nothing of the UI. The operator
    (from its own properties) and the batch script (from its options) each build one."""

    def __init__(self, **kw):
        #: "dance" (the source armature), "music", "beats_file", "bpm" or "markers".
        self.beats_from = kw.pop("beats_from", "dance")
        #: A dance source danced to music (the music below): its beats are used.
        self.dance_music = kw.pop("dance_music", False)
        #: "strip" (a sound strip of the sequencer) or "file".
        self.music_from = kw.pop("music_from", "strip")
        self.sound_strip = kw.pop("sound_strip", "")
        self.music_file = kw.pop("music_file", "")
        self.beats_file = kw.pop("beats_file", "")
        self.bpm = kw.pop("bpm", 120.0)
        self.bpm_offset = kw.pop("bpm_offset", 0.0)
        self.marker_prefix = kw.pop("marker_prefix", "")
        self.beat_every = kw.pop("beat_every", 1)
        self.nudge = kw.pop("nudge", 0.0)
        self.source_object = kw.pop("source_object", None)
        self.source_action = kw.pop("source_action", None)
        self.source_range = kw.pop("source_range", None)
        self.target_object = kw.pop("target_object")
        self.target_action = kw.pop("target_action", None)
        self.target_range = kw.pop("target_range", None)
        self.method = kw.pop("method", DEFAULTS["method"])
        self.interpolation = kw.pop("interpolation", DEFAULTS["interpolation"])
        self.preset = kw.pop("preset", DEFAULTS["preset"])
        self.weights = kw.pop("weights", None)
        self.window = kw.pop("window", None)
        self.fps = kw.pop("fps", DEFAULTS["fps"])
        self.tempo_range = kw.pop("tempo_range", None)
        self.extend_beats = kw.pop("extend_beats", DEFAULTS["extend_beats"])
        self.seed = kw.pop("seed", DEFAULTS["seed"])
        #: "source" (the whole source), "target", "scene" (to the scene's end frame) or
        #: a number of output frames.
        self.length = kw.pop("length", DEFAULTS["length"])
        #: "pace" (within the speed range) or "distance" (the paper's cost).
        self.match_cost = kw.pop("match_cost", DEFAULTS["match_cost"])
        self.min_speed = kw.pop("min_speed", DEFAULTS["min_speed"])
        self.max_speed = kw.pop("max_speed", DEFAULTS["max_speed"])
        #: "loop" (loop a cyclic target, hold a non-cyclic one) or "dynamics" (the GPDM's).
        self.continue_with = kw.pop("continue_with", DEFAULTS["continue_with"])
        self.output_name = kw.pop("output_name", "")
        #: "beats" (beats and hits), "hits" or "none".
        self.markers = kw.pop("markers", "beats")
        #: "retime" (move the original keys; dense mocap is baked) or "bake".
        self.keys = kw.pop("keys", "retime")
        #: "action" (the target's active action) or "nla" (a strip above the original).
        self.result = kw.pop("result", "action")
        #: "replace" the previous result of the same original, or "keep" it.
        self.rerun = kw.pop("rerun", "replace")
        if kw:
            raise TypeError(f"unknown settings: {', '.join(sorted(kw))}")

    @classmethod
    def from_props(cls, p, **objects):
        """From run options ``p`` (the Scene's settings or the operator's properties);
        the objects and actions from ``objects`` when given, else from ``p``."""

        def pick(name):
            return objects[name] if name in objects else getattr(p, name, None)

        return cls(
            beats_from=p.beats_from.lower(),
            dance_music=p.dance_music,
            music_from=p.music_from.lower(),
            sound_strip=p.sound_strip,
            music_file=p.music_file,
            beats_file=p.beats_file,
            bpm=p.bpm,
            bpm_offset=p.bpm_offset,
            marker_prefix=p.marker_prefix,
            beat_every=p.beat_every,
            nudge=p.nudge,
            source_object=pick("source_object"),
            source_action=pick("source_action"),
            source_range=(p.source_start, p.source_end) if p.use_source_range else None,
            target_object=pick("target_object"),
            target_action=pick("target_action"),
            target_range=(p.target_start, p.target_end) if p.use_target_range else None,
            method=p.method.lower(),
            interpolation=p.interpolation.lower(),
            preset=p.preset.lower(),
            weights=(p.weight_effort, p.weight_span, p.weight_density)
            if p.preset == "CUSTOM"
            else None,
            window=p.window if p.use_window else None,
            fps=p.analysis_fps,
            tempo_range=(p.tempo_min, p.tempo_max) if p.use_tempo_range else None,
            extend_beats=p.extend_beats,
            seed=p.seed,
            length=p.length_frames if p.length == "FRAMES" else p.length.lower(),
            match_cost=p.match_cost.lower(),
            min_speed=p.min_speed,
            max_speed=p.max_speed,
            continue_with=p.continue_with.lower(),
            output_name=p.output_name,
            markers=p.markers.lower(),
            keys=p.keys.lower(),
            result=p.result.lower(),
            rerun=p.rerun.lower(),
        )


def action_fits(action, obj, include_results=True):
    """Whether ``action`` animates bones of ``obj`` (every bone it names is one of the
    rig.s); with ``include_results=False`` onbeat's own results do not count (re-timing a
    re-timing is never what is meant). True for any action when there is no object."""
    if obj is None or obj.type != "ARMATURE":
        return True
    if not include_results and ORIGINAL_KEY in action:
        return False
    bones = obj.data.bones
    named = 0
    for fc in compat.action_fcurves(action, obj):
        path = fc.data_path
        if path.startswith('pose.bones["'):
            name = path[len('pose.bones["') :].partition('"]')[0].replace('\\"', '"')
            if bones.get(name) is None:
                return False
            named += 1
    return named > 0


def missing(settings, scene=None):
    """Why the settings cannot run, or None. Used by poll() and before every run; the
    beats of a non-dance source are checked when ``scene`` is given."""
    s = settings
    dance = s.beats_from == "dance"
    roles = (("source", s.source_object), ("target", s.target_object))
    for role, obj in roles if dance else roles[1:]:
        if obj is None:
            return f"choose a {role} armature"
        if obj.type != "ARMATURE":
            return f"the {role} '{obj.name}' is a {obj.type.lower()}, not an armature"
        if not obj.data.bones:
            return f"the {role} armature '{obj.name}' has no bones"
        action = action_of(obj, getattr(s, f"{role}_action"))
        if action is None:
            return f"the {role} '{obj.name}' has no action: assign one or choose it"
        if not compat.action_fcurves(action, obj):
            return f"the {role} action '{action.name}' has no animation for '{obj.name}'"
        if not action_fits(action, obj):
            return f"the action '{action.name}' animates bones that '{obj.name}' does not have"
    if not dance or s.dance_music:
        why = beat_source.missing(scene, s) if scene is not None else None
        if why or not dance:
            return why
    if s.source_object == s.target_object and action_of(
        s.source_object, s.source_action
    ) == action_of(s.target_object, s.target_action):
        return "source and target are the same action"
    return None


def action_of(obj, action):
    """The chosen action, else the object's current one; when that is itself an onbeat
    result, the original it was made from (running twice must not re-time a re-timing)."""
    if action is not None:
        return action
    current = obj.animation_data.action if obj.animation_data else None
    if current is None and obj.animation_data is not None:
        # A result on the NLA: the original is on the add-on's track below it.
        track = obj.animation_data.nla_tracks.get(results.NLA_ORIGINAL_TRACK)
        if track is not None and track.strips:
            return track.strips[0].action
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
    ``action`` (the new action), ``report`` (a JSON-ready dict) and ``timings``
    (seconds reading from Blender, in Rust, writing keys).

    ``blocking`` (True for :meth:`run`): wait for the native work in one go; the modal
    operator sets it False and gets a progress fraction per timer tick meanwhile."""

    def __init__(self, scene, settings):
        why = missing(settings, scene)
        if why:
            raise OnbeatUserError(why[0].upper() + why[1:])
        self.scene = scene
        self.s = settings
        self.fps = scene.render.fps / scene.render.fps_base
        self.dance = settings.beats_from == "dance"
        if self.dance:
            self.source_action = action_of(settings.source_object, settings.source_action)
            self.source_frames = _frames(self.source_action, settings.source_range, "source")
            #: Scene frame of source time 0 (the output's first frame).
            self.origin = self.source_frames[0]
            self.beats = None
            if settings.dance_music:
                try:
                    self.beats = beat_source.dance_music(scene, settings, self.fps, self.origin)
                except beat_source.BeatSourceError as exc:
                    msg = str(exc)
                    raise OnbeatUserError(msg[0].upper() + msg[1:]) from None
        else:
            self.source_action = None
            self.source_frames = None
            try:
                self.beats = beat_source.resolve(scene, settings, self.fps)
            except beat_source.BeatSourceError as exc:
                msg = str(exc)
                raise OnbeatUserError(msg[0].upper() + msg[1:]) from None
            self.origin = self.beats.origin
        self.target_action = action_of(settings.target_object, settings.target_action)
        self.target_frames = _frames(self.target_action, settings.target_range, "target")
        self.action = None
        self.report = None
        self.stage = "reading"
        self.blocking = True
        self.timings = {"read": 0.0, "rust": 0.0, "write": 0.0}
        self._samplers = []
        self._writer = None
        self._call = None

    def output_length(self):
        """The core's ``length``: "source" or "target" as they are; the scene's end frame
        and a number of frames as the seconds they span from the output's first frame
        (``origin``), at the scene's rate."""
        length = self.s.length
        if length == "scene":
            frames = self.scene.frame_end - self.origin + 1
            if frames < 2:
                raise OnbeatUserError(
                    f"The scene ends at frame {self.scene.frame_end}, before the source "
                    f"starts (frame {self.origin}): nothing to fill"
                )
            return (frames - 1) / self.fps
        if isinstance(length, (int, float)) and not isinstance(length, bool):
            if length < 2:
                raise OnbeatUserError(f"Length: {length} frames; at least 2 are needed")
            return (length - 1) / self.fps
        return length

    def run(self):
        self.blocking = True
        for _ in self.steps():
            pass
        return self

    def cancel(self):
        if self._call is not None and self._call.running:
            self._call.cancel()
        self._call = None
        if self.beats is not None:
            self.beats.close()
        for sampler in self._samplers:
            sampler.close()
        if self._writer is not None:
            self._writer.undo()
            self._writer = None
            self.action = None

    def steps(self):
        """The run as a generator of progress fractions: read (0-0.32), compute (to 0.9),
        write (to 1)."""
        tree, inputs = yield from self._read()
        nat = native()
        t0 = time.perf_counter()
        self._call = NativeCall(nat, {**inputs, **self._settings_kwargs()})
        while self._call.running:
            self._call.wait(None if self.blocking else 0.0)
            self.stage = self._call.progress.stage or "analysing"
            yield 0.32 + 0.58 * self._call.progress.fraction
        out = self._result(nat)
        self.timings["rust"] = time.perf_counter() - t0
        self.stage = "writing"
        yield 0.9

        t0 = time.perf_counter()
        frames = self._write(nat, out, tree)
        self.timings["write"] = time.perf_counter() - t0
        self.report = run_report(self, out, frames)
        results.record(
            self.scene, self.report, self.action, self.target_action, self.s.target_object
        )
        self.stage = "done"
        yield 1.0

    def _read(self):
        """Reads the armatures' poses from Blender (yielding progress up to 0.32) and the
        target's channels in the rig's basis. Returns the target's rig tree and the
        native call's arguments for what was read."""
        s = self.s
        tgt_obj = s.target_object
        tgt_bones, tgt_root = blender_io.analysis_bones(tgt_obj)
        tgt = blender_io.Track(tgt_obj, self.target_action, self.target_frames, tgt_bones)
        if self.dance:
            src_obj = s.source_object
            src_bones, src_root = blender_io.analysis_bones(src_obj)
            # The source only feeds the analysis: read it at the analysis rate when the
            # scene's rate is a whole multiple of it (the same frames the resampling would
            # pick), half the frame evaluations of a 60 fps scene.
            ratio = self.fps / s.fps
            step = int(round(ratio)) if ratio >= 2 and abs(ratio - round(ratio)) < 1e-9 else 1
            src = blender_io.Track(
                src_obj, self.source_action, self.source_frames[::step], src_bones
            )
            if src_obj == tgt_obj:
                self._samplers = [
                    blender_io.FrameSampler(self.scene, [src]),
                    blender_io.FrameSampler(self.scene, [tgt]),
                ]
            else:
                self._samplers = [blender_io.FrameSampler(self.scene, [src, tgt])]
            source_kwargs = dict(
                source_positions=src.positions,
                source_fps=self.fps / step,
                source_root=src_root,
                source_names=[src_obj.pose.bones[i].name for i in src_bones],
                **(self.beats.kwargs if self.beats is not None else {}),
            )
        else:
            self._samplers = [blender_io.FrameSampler(self.scene, [tgt])]
            source_kwargs = dict(source_positions=None, **self.beats.kwargs)
        total = sum(len(smp.frames) for smp in self._samplers)
        done = 0
        for sampler in self._samplers:
            while not sampler.done:
                t0 = time.perf_counter()
                sampler.step(64)
                self.timings["read"] += time.perf_counter() - t0
                yield 0.3 * (done + sampler.read) / total
            done += len(sampler.frames)
        nat = native()
        t0 = time.perf_counter()
        tree = RigTree(tgt_obj)
        try:
            rotations, translations = tree.motion_channels(nat, tgt.basis)
        except nat.OnbeatError as exc:
            raise OnbeatUserError(f"{tgt_obj.name}: {exc}") from exc
        self.timings["read"] += time.perf_counter() - t0
        yield 0.32
        return tree, dict(
            **source_kwargs,
            target_positions=tgt.positions,
            target_rotations=rotations,
            target_translations=translations,
            target_fps=self.fps,
            target_root=tgt_root,
            target_names=[tgt_obj.pose.bones[i].name for i in tgt_bones],
            up="z",
            joint_names=tree.names,
            parents=tree.parents,
            offsets=tree.offsets,
            motion_up=_up_in_armature(tgt_obj),
        )

    def _settings_kwargs(self):
        """The native ``transfer``'s arguments from the settings, as they are (the core
        validates them): the settings of :data:`NATIVE_SETTINGS` under their own names,
        the scene's rate as the output's and the output's length."""
        return {
            **{name: getattr(self.s, name) for name in NATIVE_SETTINGS},
            "output_fps": self.fps,
            "length": self.output_length(),
        }

    def _result(self, nat):
        """The finished native call's result, or its error as the user's or Cancelled."""
        call, self._call = self._call, None
        if self.beats is not None:
            self.beats.close()
        if call.error is not None:
            if isinstance(call.error, nat.Cancelled):
                raise Cancelled() from None
            if isinstance(call.error, nat.OnbeatError):
                raise OnbeatUserError(str(call.error)) from call.error
            raise call.error
        return call.result

    def _write(self, nat, out, tree):
        """Writes the result on a new action (keys re-timed, or baked) and its markers;
        on any failure removes what it wrote. Returns the output's scene frames."""
        s = self.s
        tgt_obj = s.target_object
        out_start = self.origin
        frames = out_start + np.arange(out["output_frames"])
        self._writer = results.ResultWriter(self.scene, tgt_obj, self.target_action, s)
        try:
            dense = blender_io.is_dense(compat.action_fcurves(self.target_action, tgt_obj))
            # A target continued past its end (looped, or its last pose held) shows
            # times the original's keys do not reach: such a result is baked.
            continued = (out.get("continuation") or {}).get("kind", "none") != "none"
            retime = s.keys == "retime" and s.method == "warp" and not dense and not continued
            keys_mode = "retime" if retime else "bake"
            name = s.output_name or f"{self.target_action.name}.onbeat"
            writer = self._writer.new_action(name)
            if keys_mode == "retime":
                self.keys = blender_io.write_retimed(
                    nat,
                    writer,
                    compat.action_fcurves(self.target_action, tgt_obj),
                    out["target_times"],
                    fps=self.fps,
                    target_start=self.target_frames[0],
                    output_start=out_start,
                )
            else:
                q_basis, loc = tree.basis_channels(nat, out["rotations"], out["translations"])
                keyed = blender_io.keyed_bones(tgt_obj, self.target_action)
                resample = self._resample_others(out, keyed)
                blender_io.write_baked(writer, tgt_obj, tree, frames, q_basis, loc, keyed, resample)
                self.keys = {"mode": "bake", "keys": int(len(frames)), "added": 0}
            self.keys["mode"] = keys_mode
            self.keys["dense_original"] = dense
            self.keys["continued"] = continued
            self.markers = self._writer.markers(
                out["beats"], out["matches"], self.scene_frame, int(frames[-1])
            )
            # Nothing can fail past this point (it replaces the previous result).
            self.action = self._writer.finish()
        except Exception:
            self.cancel()
            raise
        self._writer = None
        return frames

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

    def scene_frame(self, analysis_frame):
        return int(round(self.origin + analysis_frame * self.fps / self.s.fps))


class Cancelled(Exception):
    """The run was cancelled (Esc) while the native work was going."""
