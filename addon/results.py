"""Where a run's result goes, and what it leaves: the new action (the target's active
action, or a strip above the original in the NLA), the previous result replaced or kept,
the timeline markers of the run, and the Result panel's summary.

Nothing the add-on makes vanishes on save unless the user deletes it: every result and
the original get a fake user. A failure before :meth:`ResultWriter.finish` undoes
everything written (:meth:`ResultWriter.undo`).
"""

import json

import bpy

from . import compat

#: Custom property on a result action: the name of the action it was made from.
ORIGINAL_KEY = "onbeat_original"
#: Custom property on a result action: the object it was made for.
OBJECT_KEY = "onbeat_object"
#: Name of the NLA tracks the add-on makes.
NLA_TRACK = "onbeat"
NLA_ORIGINAL_TRACK = "onbeat original"


def is_result(action, original=None):
    return (
        action is not None
        and ORIGINAL_KEY in action
        and (original is None or action[ORIGINAL_KEY] == original.name)
    )


class ResultWriter:
    """Writes one run's result for ``obj`` made from ``original`` with settings ``s``:
    :meth:`new_action`, then :meth:`markers`, then :meth:`finish`, which cannot fail;
    :meth:`undo` before that takes everything back."""

    def __init__(self, scene, obj, original, s):
        self.scene, self.obj, self.original, self.s = scene, obj, original, s
        self.writer = None
        self._assignment = compat.ActionAssignment(obj)
        self._tracks = []
        self._markers = None  # (earlier record, markers made) once markers() ran

    def new_action(self, name):
        self.writer = compat.ActionWriter(self.obj, name)
        return self.writer

    def previous(self):
        """The result this run replaces: the target's current action, else the last run's
        result, when either is a result of the same original on the same object."""
        ad = self.obj.animation_data
        candidates = [ad.action if ad else None]
        p = getattr(self.scene, "onbeat", None)
        if p is not None and p.result_object == self.obj:
            candidates.append(p.result_action)
        for a in candidates:
            if is_result(a, self.original) and a != self.writer.action:
                return a
        return None

    def finish(self):
        """Puts the new action in place; after this nothing can fail."""
        action = self.writer.action
        action[ORIGINAL_KEY] = self.original.name
        action[OBJECT_KEY] = self.obj.name
        previous = self.previous() if self.s.rerun == "replace" else None
        if self.s.result == "nla":
            compat.remove_nla_tracks_of(self.obj, self.original, NLA_ORIGINAL_TRACK)
            self._tracks = compat.push_to_nla(
                self.obj, action, self.original, NLA_TRACK, NLA_ORIGINAL_TRACK
            )
        else:
            self.writer.assign()
        action.use_fake_user = True
        self.original.use_fake_user = True
        if previous is not None:
            name = previous.name
            compat.remove_nla_tracks_of(self.obj, previous)
            bpy.data.actions.remove(previous)
            if not self.s.output_name:
                action.name = name
        return action

    def undo(self):
        if self._markers is not None:
            earlier, made = self._markers
            clear_markers(self.scene)
            for name, frame in earlier:
                self.scene.timeline_markers.new(name, frame=frame)
            _set_record(self.scene, earlier)
            self._markers = None
        for track in self._tracks:
            self.obj.animation_data.nla_tracks.remove(track)
        self._tracks = []
        self._assignment.restore()
        if self.writer is not None:
            self.writer.discard()
            self.writer = None

    def markers(self, beats, matches, to_frame, last_frame):
        """Replaces the markers of earlier runs by this run's (as chosen): ``b1, b2...``
        for beats, ``h1, h2...`` for the beats hit by a key moment, none past the
        result's ``last_frame`` (a beat there has nothing on it). Returns their names.
        Undone by :meth:`undo`."""
        earlier = _record(self.scene)
        clear_markers(self.scene)
        self._markers = (earlier, [])
        if self.s.markers == "none":
            return []
        hit = sorted({beat for _, beat in matches})
        made = []
        for k, beat in enumerate(beats):
            if to_frame(beat) > last_frame:
                break
            if beat in hit:
                made.append((f"h{hit.index(beat) + 1}", to_frame(beat)))
            elif self.s.markers == "beats":
                made.append((f"b{k + 1}", to_frame(beat)))
        for name, frame in made:
            self.scene.timeline_markers.new(name, frame=frame)
        _set_record(self.scene, made)
        self._markers = (earlier, made)
        return [name for name, _ in made]


def _record(scene):
    p = getattr(scene, "onbeat", None)
    try:
        return [tuple(m) for m in json.loads(p.marker_record)] if p is not None else []
    except ValueError:
        return []


def _set_record(scene, made):
    p = getattr(scene, "onbeat", None)
    if p is not None:
        p.marker_record = json.dumps([list(m) for m in made])


def clear_markers(scene):
    """Removes the markers the add-on made (and only those: a marker of the same name at
    another frame, or one the user renamed, stays). Returns how many it removed."""
    made = set(_record(scene))
    gone = [m for m in scene.timeline_markers if (m.name, m.frame) in made]
    for m in gone:
        scene.timeline_markers.remove(m)
    _set_record(scene, [])
    return len(gone)


def record(scene, report, action, original, obj):
    """The Result panel's summary of the run just made."""
    p = getattr(scene, "onbeat", None)
    if p is None:
        return
    p.result_action = action
    p.result_original = original
    p.result_object = obj
    p.result_tempo = report.get("tempo_bpm") or 0.0
    p.result_beats = len(report["beats"])
    p.result_matches = len(report["matches"])
    p.result_points = len(report["feature_points"])
    keys = report["keys"]
    p.result_keys = (
        f"{keys['keys']} keys retimed, {keys['added']} added"
        if keys["mode"] == "retime"
        else "baked: a key on every frame"
    )
    p.result_length = length_summary(report)
    p.result_speed = speed_summary(report)
    p.result_music = music_summary(report)
    p.result_level = level_summary(report)
    p.result_next_level, (p.result_next_min, p.result_next_max) = next_level(report)


def length_summary(report):
    """'16.0 s, the target looped' and the like: how long the result is, how the target
    was carried to that length and how long its first pose waits for a late first beat
    (empty for a report without it)."""
    if "output_seconds" not in report:
        return ""
    text = f"{report['output_seconds']:.1f} s"
    cont = report.get("continuation") or {}
    kind = cont.get("kind", "none")
    if kind == "loop":
        joins = len(cont.get("joins") or [])
        text += f", target looped ({joins} join{'s' if joins != 1 else ''})"
    elif kind == "hold":
        held = cont.get("held_from")
        text += ", last pose held" + (f" from {held:.1f} s" if held is not None else "")
    waiting = (report.get("speed") or {}).get("waiting_frames") or 0
    fps = report.get("output_fps")
    if waiting and fps:
        text += f", waits {waiting / fps:.1f} s at start"
    return text


def music_summary(report):
    """'1.02x the music's tempo (beat), F 0.31, +14 ms': a dance run with its music, the
    dance's own beats against the music's (empty otherwise)."""
    check = report.get("music_check")
    if not check:
        return ""
    ratio, level, f = check["tempo_ratio"], check["level"], check["f_measure"]
    text = f"{ratio:.2f}x the music's tempo ({level}), F {f:.2f}"
    median = check.get("median_offset")
    if median is not None:
        text += f", {1000 * median:+.0f} ms"
    return text


def _runner_up(report):
    """The best other metrical level of the report's source, a dance's or a song's (a dict
    of `level_evidence`'s `alternatives`), or None (given beats, a range that leaves no
    other level)."""
    others = (report.get("level_evidence") or {}).get("alternatives") or []
    return others[0] if others else None


def _level_name(level):
    """'3/2 at 137 BPM': one alternative as the Level line and its button both name it."""
    return f"{level['relation']} at {level['bpm']:.0f} BPM"


def level_summary(report, with_score=False):
    """'steps (next: 3/2 at 137 BPM)': which evidence chose the source's beat level, and the
    best other metrical level, which a Tempo Range around it takes; `with_score` adds its
    score over the chosen level's (the panel's line has no room for it). Empty for a
    report without it."""
    evidence = report.get("level_evidence")
    if not evidence:
        return ""
    text = evidence["decided_by"]
    if text.startswith("music"):
        # "music: onset tempogram", "music (song.wav)": the sidebar has room for the
        # kind of evidence and the next level, not for the file's name.
        text = "music"
    best = _runner_up(report)
    if best:
        score = f", {best['relative_score']:.2f} of the score" if with_score else ""
        text += f" (next: {_level_name(best)}{score})"
    return text


def next_level(report):
    """('3/2 at 137 BPM', (130.2, 143.9)): the runner-up beat level of a dance or a song
    and the Tempo Range the native core says takes it; ('', (0, 0)) when there is none
    (given beats, or a range that leaves no other level)."""
    best = _runner_up(report)
    if not best:
        return "", (0.0, 0.0)
    lo, hi = best["tempo_range"]
    return _level_name(best), (lo, hi)


def speed_summary(report):
    """'0.92x-1.21x; 97 % within 0.67x-1.50x': the 5th to 95th percentile of the playback
    speed, then the share of frames inside the allowed range (empty for a report without
    it). The Last Run panel shows the two parts on two lines (split at '; '), as one line
    is cut off at the sidebar's default width."""
    sp = report.get("speed")
    if not sp:
        return ""
    return (
        f"{sp['p5']:.2f}x-{sp['p95']:.2f}x; {100 * sp['inside']:.0f} % within "
        f"{sp['min_speed']:.2f}x-{sp['max_speed']:.2f}x"
    )
