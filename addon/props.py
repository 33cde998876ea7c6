"""The run's settings.

:func:`run_options` are the settings of a run that the redo panel (F9, Adjust Last
Operation) may change: the operator carries them as its own properties, and the Scene's
:class:`OnbeatSettings` (``scene.onbeat``, what the sidebar panel shows) carries the same
ones plus the armatures and actions, which an operator cannot hold, and the summary of
the last run. Adding a setting is one entry here and one ``prop`` line in ``ui.py``.
"""

import bpy
from bpy.props import (
    BoolProperty,
    EnumProperty,
    FloatProperty,
    IntProperty,
    PointerProperty,
    StringProperty,
)

from . import job
from .core_defaults import DEFAULTS, NAMES, custom_weights


def _items(kind, texts):
    """EnumProperty items in the order of the binding's list of ``kind`` names (the Rust
    enum's), each with its label and description from ``texts`` (UI text only)."""
    names = NAMES.get(kind) or list(texts)
    return [(name.upper(), *texts.get(name, (name.title(), name.title()))) for name in names]


PRESETS = _items(
    "preset",
    {
        "walk": ("Walk", "Weights for a walk: weight effort first"),
        "run": ("Run", "Weights for a run or jog: more motion density"),
        "dance": ("Dance", "Weights for a dance: weight effort above one half"),
    },
) + [("CUSTOM", "Custom", "Your own weights of effort, span and density")]

METHODS = _items(
    "method",
    {
        "warp": ("Warp", "Re-time the original poses: fast, exact, keeps your keys editable"),
        "gpdm": ("GPDM", "New in-between poses drawn from a learned model (always baked)"),
    },
)

TIME_MAPS = _items(
    "interpolation",
    {
        "steady": (
            "Steady",
            "Natural speed held around each key moment, changes between them: "
            "the key moments land on their beats most reliably",
        ),
        "linear": ("Linear", "Constant speed between key moments, a jump at each"),
        "cubic": ("Cubic", "Smooth speed, changing at the key moments"),
        "quintic": ("Quintic", "Smooth speed, steady right at each key moment"),
    },
)

KEYS = [
    (
        "RETIME",
        "Retime Keys",
        "Move your keys to their new times (handles follow the speed; a key is added only "
        "where the timing bends too much). Mocap with a key on every frame is baked",
    ),
    ("BAKE", "Bake", "A key on every frame"),
]

RESULTS = [
    ("ACTION", "Action", "The new action becomes the target's active action"),
    ("NLA", "NLA Strip", "The new action on a strip of a new NLA track, the original below"),
]

RERUN = [
    ("REPLACE", "Replace", "A new run replaces the previous result of the same action"),
    ("KEEP", "Keep", "Every run makes a new action; earlier results are kept"),
]

BEATS_FROM = [
    ("DANCE", "Dance", "The beats of a rhythmic motion: the source armature's action"),
    ("MUSIC", "Music", "The beats of a song: a sound strip of the sequencer or a sound file"),
    ("BEATS_FILE", "Beats File", "Beat times from a file: one time in seconds per line"),
    ("BPM", "BPM", "An exact grid: a tempo and the time of the first beat"),
    ("MARKERS", "Markers", "The scene's timeline markers (those onbeat made are left out)"),
]

MUSIC_FROM = [
    ("STRIP", "Sound Strip", "A sound strip of the scene's sequencer"),
    (
        "FILE",
        "File",
        "A sound file on disk: any format Blender plays (WAV, MP3, FLAC, OGG, AAC...)",
    ),
]

LENGTHS = [
    (
        "SOURCE",
        "Whole Source",
        "As long as the dance or the music: a short target is continued (looped when it is "
        "cyclic, its last pose held when not)",
    ),
    ("TARGET", "Target Only", "Until the target ends (the paper's output: may stop early)"),
    ("SCENE", "Scene End", "Until the scene's end frame"),
    ("FRAMES", "Frames", "This many frames from the start of the source"),
]

PACES = _items(
    "match_cost",
    {
        "pace": (
            "Natural Pace",
            "Keep the playback speed within the speed range: a step skips a beat rather "
            "than rushing onto it",
        ),
        "distance": (
            "Nearest Beats",
            "The paper's matching: every key moment on a beat near its own time, whatever "
            "speed that takes",
        ),
    },
)

CONTINUATIONS = _items(
    "continue_with",
    {
        "loop": (
            "Loop",
            "A cyclic target is looped at a matched loop point (root motion carried on), "
            "a non-cyclic one holds its last pose",
        ),
        "dynamics": (
            "Model Dynamics",
            "The target's GPDM runs on from its last frame: no repeated clip, but the "
            "poses drift from the target's (slower: one model is learned)",
        ),
    },
)

MARKERS = [
    ("BEATS", "Beats and Hits", "Mark every beat (b1, b2...) and the beats hit (h1, h2...)"),
    ("HITS", "Hits", "Mark only the beats a key moment lands on (h1, h2...)"),
    ("NONE", "None", "No timeline markers"),
]


def run_options():
    """The settings of a run, as ``{name: property}`` (a fresh set for each class)."""
    return {
        "beats_from": EnumProperty(
            name="Beats From",
            items=BEATS_FROM,
            default="DANCE",
            description="Where the beats come from",
        ),
        "dance_music": BoolProperty(
            name="With Its Music",
            default=False,
            description="The dance was danced to music (a sound strip or a sound file): the "
            "music's beats decide the beat level and phase, and the dance's own beats are "
            "checked against them (shown in Last Run)",
        ),
        "music_from": EnumProperty(
            name="Music", items=MUSIC_FROM, default="STRIP", description="Which music"
        ),
        "sound_strip": StringProperty(
            name="Sound Strip",
            default="",
            description="The sound strip whose music gives the beats (empty: the first one)",
        ),
        "music_file": StringProperty(
            name="Sound File", subtype="FILE_PATH", description="A WAV, FLAC or OGG file"
        ),
        "beats_file": StringProperty(
            name="Beats File",
            subtype="FILE_PATH",
            description="One beat time in seconds per line (.txt, .beats, .csv; Audacity labels)",
        ),
        "bpm": FloatProperty(
            name="BPM", default=120.0, min=1.0, max=1000.0, description="Beats per minute"
        ),
        "bpm_offset": FloatProperty(
            name="First Beat",
            default=0.0,
            unit="TIME_ABSOLUTE",
            description="Time of the first beat after the scene's start, seconds",
        ),
        "marker_prefix": StringProperty(
            name="Marker Prefix",
            default="",
            description="Use only the markers whose name starts with this (empty: all)",
        ),
        "beat_every": IntProperty(
            name="Every Nth Beat",
            default=1,
            min=1,
            max=64,
            description="Use every Nth beat (2: half the tempo)",
        ),
        "nudge": FloatProperty(
            name="Nudge",
            default=0.0,
            unit="TIME_ABSOLUTE",
            description="Shift every beat by this many seconds (negative: earlier)",
        ),
        "use_source_range": BoolProperty(
            name="Source Range", description="Use only these frames of the source"
        ),
        "source_start": IntProperty(name="Start", default=1, description="First source frame"),
        "source_end": IntProperty(name="End", default=250, description="Last source frame"),
        "use_target_range": BoolProperty(
            name="Target Range", description="Use only these frames of the target"
        ),
        "target_start": IntProperty(name="Start", default=1, description="First target frame"),
        "target_end": IntProperty(name="End", default=250, description="Last target frame"),
        "preset": EnumProperty(
            name="Motion Type",
            items=PRESETS,
            default=DEFAULTS["preset"].upper(),
            description="What kind of motion the target is: how its key moments are found",
        ),
        "weight_effort": FloatProperty(
            name="Effort",
            default=custom_weights()[0],
            min=0.0,
            max=1.0,
            description="Weight of weight effort (how hard the body accelerates)",
        ),
        "weight_span": FloatProperty(
            name="Span",
            default=custom_weights()[1],
            min=0.0,
            max=1.0,
            description="Weight of motion span (how far the limbs reach)",
        ),
        "weight_density": FloatProperty(
            name="Density",
            default=custom_weights()[2],
            min=0.0,
            max=1.0,
            description="Weight of motion density (how much moves at once)",
        ),
        "method": EnumProperty(name="Method", items=METHODS, default=DEFAULTS["method"].upper()),
        "interpolation": EnumProperty(
            name="Time Map",
            items=TIME_MAPS,
            default=DEFAULTS["interpolation"].upper(),
            description="How the playback speed runs between the key moments",
        ),
        "seed": IntProperty(
            name="Seed", default=DEFAULTS["seed"], min=0, description="Seed of the GPDM"
        ),
        "length": EnumProperty(
            name="Length",
            items=LENGTHS,
            default="SOURCE",
            description="How long the new action is",
        ),
        "length_frames": IntProperty(
            name="Frames", default=250, min=1, description="Length of the new action in frames"
        ),
        "continue_with": EnumProperty(
            name="Continue With",
            items=CONTINUATIONS,
            default=DEFAULTS["continue_with"].upper(),
            description="How a target shorter than the new action goes on past its end",
        ),
        "match_cost": EnumProperty(
            name="Pace",
            items=PACES,
            default=DEFAULTS["match_cost"].upper(),
            description="How key moments are matched to beats",
        ),
        "min_speed": FloatProperty(
            name="Slowest",
            default=DEFAULTS["min_speed"],
            min=0.05,
            max=1.0,
            description="Slowest playback speed allowed (1: the target's own speed)",
        ),
        "max_speed": FloatProperty(
            name="Fastest",
            default=DEFAULTS["max_speed"],
            min=1.0,
            max=10.0,
            description="Fastest playback speed allowed (1: the target's own speed)",
        ),
        "keys": EnumProperty(
            name="Keys",
            items=KEYS,
            default="RETIME",
            description="What the new action's keys are",
        ),
        "result": EnumProperty(
            name="Result",
            items=RESULTS,
            default="ACTION",
            description="Where the new action goes",
        ),
        "rerun": EnumProperty(
            name="Previous Result",
            items=RERUN,
            default="REPLACE",
            description="What a new run does with the previous result",
        ),
        "output_name": StringProperty(
            name="Name",
            default="",
            description="Name of the new action (empty: the target action's name + .onbeat)",
        ),
        "markers": EnumProperty(
            name="Markers",
            items=MARKERS,
            default="BEATS",
            description="Timeline markers of the run (earlier ones are replaced)",
        ),
        "use_window": BoolProperty(
            name="Custom Window",
            description="Set the analysis window yourself "
            f"(off: {DEFAULTS['window_seconds']:g} seconds)",
        ),
        "window": IntProperty(
            name="Window",
            default=DEFAULTS["window"],
            min=4,
            description="Analysis window in analysis frames (at the analysis rate)",
        ),
        "analysis_fps": FloatProperty(
            name="Analysis Rate",
            default=DEFAULTS["fps"],
            min=1.0,
            max=240.0,
            description="Frames per second at which the motions are analysed",
        ),
        "use_tempo_range": BoolProperty(
            name="Tempo Range", description="Limit the source's tempo (beats per minute)"
        ),
        "tempo_min": FloatProperty(name="Min BPM", default=60.0, min=1.0),
        "tempo_max": FloatProperty(name="Max BPM", default=180.0, min=1.0),
        "extend_beats": BoolProperty(
            name="Extend Beats",
            default=DEFAULTS["extend_beats"],
            description="When the source has fewer beats than the target has key moments, "
            "continue its beats at its tempo",
        ),
    }


RUN_OPTION_NAMES = tuple(run_options())


def _is_armature(_self, obj):
    return obj.type == "ARMATURE"


def _source_action_fits(self, action):
    return job.action_fits(action, self.source_object)


def _target_action_fits(self, action):
    return job.action_fits(action, self.target_object, include_results=False)


def _fit_range(role):
    """On choosing an object or action: the range fields follow the clip's frames, so
    ticking the range starts from the clip (not from 1-250)."""

    def update(self, _context):
        obj = getattr(self, f"{role}_object")
        action = job.action_of(obj, getattr(self, f"{role}_action")) if obj else None
        if action is not None:
            start, end = action.frame_range
            setattr(self, f"{role}_start", int(round(start)))
            setattr(self, f"{role}_end", int(round(end)))

    return update


class OnbeatSettings(bpy.types.PropertyGroup):
    __annotations__ = {
        "source_object": PointerProperty(
            name="Source",
            type=bpy.types.Object,
            poll=_is_armature,
            update=_fit_range("source"),
            description="Armature whose motion carries the rhythm (a dance)",
        ),
        "source_action": PointerProperty(
            name="Source Action",
            type=bpy.types.Action,
            poll=_source_action_fits,
            update=_fit_range("source"),
            description="Action of the source to analyse (empty: its current action); "
            "only actions that animate the source's bones are offered",
        ),
        "target_object": PointerProperty(
            name="Target",
            type=bpy.types.Object,
            poll=_is_armature,
            update=_fit_range("target"),
            description="Armature whose motion is re-timed onto the source's beats",
        ),
        "target_action": PointerProperty(
            name="Target Action",
            type=bpy.types.Action,
            poll=_target_action_fits,
            update=_fit_range("target"),
            description="Action of the target to re-time (empty: its current action); never "
            "modified. Only actions that animate the target's bones are offered",
        ),
        **run_options(),
        # The last run, for the Result panel (saved with the file).
        "result_action": PointerProperty(name="Result", type=bpy.types.Action),
        "result_original": PointerProperty(name="Original", type=bpy.types.Action),
        "result_object": PointerProperty(name="Result Object", type=bpy.types.Object),
        "result_tempo": FloatProperty(name="Tempo"),
        "result_beats": IntProperty(name="Beats"),
        "result_matches": IntProperty(name="Key Moments on Beats"),
        "result_points": IntProperty(name="Key Moments"),
        "result_keys": StringProperty(name="Keys"),
        "result_length": StringProperty(name="Length"),
        "result_speed": StringProperty(name="Speed"),
        "result_music": StringProperty(name="Dance Against Its Music"),
        "result_level": StringProperty(name="Beat Level"),
        # The runner-up beat level of the last run and the Tempo Range that takes it.
        "result_next_level": StringProperty(name="Next Beat Level"),
        "result_next_min": FloatProperty(name="Next Level Min BPM"),
        "result_next_max": FloatProperty(name="Next Level Max BPM"),
        #: JSON list of [name, frame] of the markers the add-on made (and only those).
        "marker_record": StringProperty(name="Markers Made", default="[]"),
    }


def register():
    bpy.utils.register_class(OnbeatSettings)
    bpy.types.Scene.onbeat = PointerProperty(type=OnbeatSettings)


def unregister():
    del bpy.types.Scene.onbeat
    bpy.utils.unregister_class(OnbeatSettings)
