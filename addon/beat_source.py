"""Beats that do not come from a dance: music (a sound strip or a file), a beats file, a
BPM grid or the timeline's markers. Blender I/O only: which file, which strip, which
markers, and where source time 0 sits on the scene's timeline; decoding, beat tracking,
thinning and shifting all happen in the native core (``onbeat_native.transfer``'s
``source_*`` arguments).

The sound is decoded by the core from its path: ``bpy.path.abspath`` of the sound's
file, or a temporary copy of a packed sound. A sound the core does not read (AAC/M4A,
AC-3, ...: ``onbeat_native.names()["music_extensions"]`` lists what it reads) is first
decoded by Blender's own audio library, ``aud``, into a temporary WAV, so that any sound
Blender plays gives beats. The bpy module from PyPI has no ``aud`` (no audio at all):
there such a sound is refused with a message that says so.
"""

import os
import struct
import tempfile

import bpy

from . import compat, results
from .core_defaults import NAMES


class BeatSourceError(Exception):
    """A problem with the chosen beats (message for the user)."""


def _made_by_onbeat(scene):
    return set(results._record(scene))


def source_markers(scene, prefix):
    """The markers that give beats: those whose name starts with ``prefix`` (all when it
    is empty), never the ones onbeat made; sorted by frame, one per frame."""
    made = _made_by_onbeat(scene)
    frames = sorted(
        {
            m.frame
            for m in scene.timeline_markers
            if m.name.startswith(prefix) and (m.name, m.frame) not in made
        }
    )
    return frames


def sound_strip(scene, name):
    """The sound strip called ``name``, or the first one when ``name`` is empty."""
    strips = compat.sound_strips(scene)
    if name:
        for s in strips:
            if s.name == name:
                return s
        raise BeatSourceError(f"there is no sound strip '{name}' in the sequencer")
    if not strips:
        raise BeatSourceError("the scene's sequencer has no sound strip: add one or pick a file")
    return strips[0]


def _file(path, what):
    if not path:
        raise BeatSourceError(f"choose a {what}")
    full = bpy.path.abspath(path)
    if not os.path.isfile(full):
        raise BeatSourceError(f"the {what} '{full}' does not exist")
    return full


def missing(scene, s):
    """Why the chosen beats cannot be used, or None (poll() and before every run)."""
    try:
        if s.beats_from == "music" or (s.beats_from == "dance" and s.dance_music):
            if s.music_from == "strip":
                strip = sound_strip(scene, s.sound_strip)
                why = compat.strip_retimed(strip)
                if why:
                    return f"the sound strip '{strip.name}' cannot give beats: {why}"
                if strip.sound is not None:
                    return _unconvertible(strip.sound.filepath)
            else:
                return _unconvertible(_file(s.music_file, "sound file"))
        elif s.beats_from == "beats_file":
            _file(s.beats_file, "beats file")
        elif s.beats_from == "markers":
            n = len(source_markers(scene, s.marker_prefix))
            if n < 2:
                which = f"starting with '{s.marker_prefix}'" if s.marker_prefix else "of yours"
                return f"{n} timeline marker(s) {which}: at least 2 are needed"
    except BeatSourceError as exc:
        return str(exc)
    return None


class Resolved:
    """The native source arguments (``kwargs``), the scene frame of source time 0
    (``origin``), what to say about it in the report (``info``), and temporary files to
    remove after the run (:meth:`close`)."""

    def __init__(self, kwargs, origin, info, temp=None):
        self.kwargs = kwargs
        self.origin = origin
        self.info = info
        self._temp = temp

    def close(self):
        if self._temp is not None:
            self._temp.cleanup()
            self._temp = None


def _sound_file(sound):
    """A path the core can decode for ``sound``: its file, or a temporary copy of the
    packed data. Returns (path, TemporaryDirectory or None)."""
    if sound.packed_file is not None:
        temp = tempfile.TemporaryDirectory(prefix="onbeat-sound-")
        ext = os.path.splitext(sound.filepath)[1] or ".wav"
        path = os.path.join(temp.name, "packed" + ext)
        with open(path, "wb") as f:
            f.write(sound.packed_file.data)
        return path, temp
    path = bpy.path.abspath(sound.filepath, library=sound.library)
    if not os.path.isfile(path):
        raise BeatSourceError(f"the sound '{sound.name}' has no file at '{path}'")
    return path, None


def _write_float_wav(path, samples, rate):
    """``samples`` (a float32 array, frames x channels, as ``aud.Sound.data()`` gives it)
    as a 32-bit float WAV: the samples exactly as Blender decoded them."""
    channels = samples.shape[1]
    data = samples.astype("<f4", copy=False).tobytes()
    fmt = struct.pack("<HHIIHH", 3, channels, rate, rate * channels * 4, channels * 4, 32)
    with open(path, "wb") as f:
        f.write(b"RIFF" + struct.pack("<I", 4 + 8 + len(fmt) + 8 + len(data)) + b"WAVE")
        f.write(b"fmt " + struct.pack("<I", len(fmt)) + fmt)
        f.write(b"data" + struct.pack("<I", len(data)))
        f.write(data)


def _extension(path):
    return os.path.splitext(path)[1].lower().lstrip(".")


def _core_reads(path):
    readable = NAMES.get("music_extensions")
    return not readable or _extension(path) in readable


def _aud():
    """Blender's audio module, or None where Blender has no audio (bpy from PyPI 4.2)."""
    try:
        import aud
    except ImportError:
        return None
    return aud


def _unconvertible(path):
    """Why the sound at ``path`` can give no beats here, or None: the core does not read
    its format and this Blender cannot convert it."""
    if _core_reads(path) or _aud() is not None:
        return None
    ext = _extension(path)
    what = f"is a .{ext} file" if ext else "has no file extension"
    return (
        f"the sound '{path}' {what}, which onbeat does not read "
        f"({', '.join(NAMES['music_extensions'])}), and this Blender has no audio support "
        "to convert it: convert it to WAV, FLAC, OGG or MP3"
    )


def _decodable(path, temp):
    """``path`` when the core reads it, else a temporary WAV of it decoded by Blender's
    ``aud``, in ``temp`` (made when None). Returns (path, TemporaryDirectory or None);
    on failure ``temp`` is removed, whoever made it."""
    if _core_reads(path):
        return path, temp
    try:
        aud = _aud()
        if aud is None:
            raise BeatSourceError(_unconvertible(path))
        try:
            sound = aud.Sound(path)
            rate, channels = int(sound.specs[0]), int(sound.specs[1])
            # A file aud opens without a rate (garbage named .ac3 does) would crash
            # Blender in ``data()`` (a division by zero): refused before it is read.
            if rate <= 0 or channels <= 0:
                raise BeatSourceError(
                    f"Blender decoded no audio from '{os.path.basename(path)}' (it states "
                    f"{rate} Hz, {channels} channels): {path}"
                )
            samples = sound.data()
        except BeatSourceError:
            raise
        except Exception as exc:  # aud raises its own error types
            raise BeatSourceError(f"Blender cannot decode the sound '{path}': {exc}") from exc
        if samples.ndim != 2 or samples.shape[0] == 0:
            raise BeatSourceError(f"Blender decoded no audio from the sound '{path}'")
        if temp is None:
            temp = tempfile.TemporaryDirectory(prefix="onbeat-sound-")
        wav = os.path.join(temp.name, "converted.wav")
        try:
            _write_float_wav(wav, samples, rate)
        except OSError as exc:
            msg = f"cannot write the sound '{path}' converted to WAV: {exc}"
            raise BeatSourceError(msg) from exc
    except BeatSourceError:
        if temp is not None:
            temp.cleanup()
        raise
    return wav, temp


def _music(scene, s):
    """The chosen music: (path the core decodes, scene frame of its time 0, report info,
    temporary directory or None)."""
    if s.music_from == "strip":
        strip = sound_strip(scene, s.sound_strip)
        why = compat.strip_retimed(strip)
        if why:
            raise BeatSourceError(f"the sound strip '{strip.name}' cannot give beats: {why}")
        if strip.sound is None:
            raise BeatSourceError(f"the sound strip '{strip.name}' has no sound")
        path, temp = _sound_file(strip.sound)
        # Audio time t plays at frame_start + t * fps - (frames trimmed off its start).
        origin = strip.frame_start - compat.strip_content_start(strip)
        info = {"kind": "music", "strip": strip.name, "path": path}
        decodable, temp = _decodable(path, temp)
        return decodable, origin, info, temp
    path = _file(s.music_file, "sound file")
    decodable, temp = _decodable(path, None)
    return decodable, scene.frame_start, {"kind": "music", "path": path}, temp


def dance_music(scene, s, fps, dance_origin):
    """The music a dance source was danced to (``s.dance_music``): the native
    ``dance_music`` arguments, its time 0 put on the dance's clock (the dance's time 0
    plays at scene frame ``dance_origin``, the music's where its strip or the scene
    starts). ``origin`` stays the dance's."""
    path, origin, info, temp = _music(scene, s)
    offset = (origin - dance_origin) / fps
    kwargs = {"dance_music": path, "dance_music_offset": offset}
    return Resolved(kwargs, dance_origin, {**info, "origin_frame": origin}, temp)


def resolve(scene, s, fps):
    """The native arguments for the chosen beats (``s.beats_from`` other than "dance")."""
    start = scene.frame_start
    edit = {"beat_every": s.beat_every, "nudge": s.nudge}
    if s.beats_from == "music":
        path, origin, info, temp = _music(scene, s)
        return Resolved({"source_music": path, **edit}, origin, info, temp)
    if s.beats_from == "beats_file":
        path = _file(s.beats_file, "beats file")
        return Resolved({"source_beats_file": path, **edit}, start, {"kind": "beats", "path": path})
    if s.beats_from == "bpm":
        return Resolved(
            {"source_bpm": s.bpm, "source_offset": s.bpm_offset, **edit},
            start,
            {"kind": "beats", "bpm": s.bpm, "offset": s.bpm_offset},
        )
    if s.beats_from == "markers":
        frames = [f for f in source_markers(scene, s.marker_prefix) if f >= start]
        if len(frames) < 2:
            raise BeatSourceError(
                f"{len(frames)} timeline marker(s) at or after the scene's start frame "
                f"{start}: at least 2 are needed"
            )
        times = [(f - start) / fps for f in frames]
        end = max(scene.frame_end, frames[-1])
        return Resolved(
            {"source_beats": times, "source_duration": (end - start) / fps, **edit},
            start,
            {"kind": "beats", "markers": len(frames), "prefix": s.marker_prefix},
        )
    raise BeatSourceError(f"unknown beats source '{s.beats_from}'")
