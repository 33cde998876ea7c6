"""The run's settings: a PropertyGroup on the Scene (``scene.onbeat``)."""

import bpy
from bpy.props import (
    BoolProperty,
    EnumProperty,
    FloatProperty,
    FloatVectorProperty,
    IntProperty,
    PointerProperty,
    StringProperty,
)


def _is_armature(_self, obj):
    return obj.type == "ARMATURE"


def _native_names():
    """The names each choice accepts, owned by the Rust enums (``onbeat_native.names()``);
    empty when the wheel is not installed (the add-on still registers, and says so when
    run)."""
    try:
        import onbeat_native
    except ImportError:  # pragma: no cover - depends on the installation
        return {}
    return onbeat_native.names()


def _items(kind, texts):
    """EnumProperty items in the order of the binding's list of ``kind`` names (the Rust
    enum's), each with its label and description from ``texts`` (UI text only)."""
    names = _native_names().get(kind) or list(texts)
    return [(name.upper(), *texts.get(name, (name.title(), name.title()))) for name in names]


PRESETS = _items(
    "preset",
    {
        "walk": ("Walk", "Weights for a walk: weight effort first"),
        "run": ("Run", "Weights for a run or jog: more motion density"),
        "dance": ("Dance", "Weights for a dance: weight effort above one half"),
    },
) + [("CUSTOM", "Custom", "Your own weights (effort, span, density)")]

METHODS = _items(
    "method",
    {
        "warp": ("Warp", "Monotone time map through the matched points: fast and exact"),
        "gpdm": ("GPDM", "New in-between poses drawn from a Gaussian process dynamical model"),
    },
)

TIME_MAPS = _items(
    "interpolation",
    {
        "steady": (
            "Steady",
            "Natural speed held around each matched point, changes between them: "
            "the feature points land on their beats most reliably",
        ),
        "linear": ("Linear", "Constant speed between matched points, a jump at each"),
        "cubic": ("Cubic", "Monotone cubic: smooth speed, changing at the matched points"),
        "quintic": ("Quintic", "Monotone quintic: smooth speed, steady right at each point"),
    },
)


class OnbeatSettings(bpy.types.PropertyGroup):
    source_object: PointerProperty(
        name="Source",
        type=bpy.types.Object,
        poll=_is_armature,
        description="Armature whose motion carries the rhythm (a dance)",
    )
    source_action: PointerProperty(
        name="Source Action",
        type=bpy.types.Action,
        description="Action of the source to analyse (empty: its current action)",
    )
    use_source_range: BoolProperty(
        name="Source Range", description="Use only these frames of the source"
    )
    source_start: IntProperty(name="Start", default=1)
    source_end: IntProperty(name="End", default=250)

    target_object: PointerProperty(
        name="Target",
        type=bpy.types.Object,
        poll=_is_armature,
        description="Armature whose motion is re-timed onto the source's beats",
    )
    target_action: PointerProperty(
        name="Target Action",
        type=bpy.types.Action,
        description="Action of the target to re-time (empty: its current action); never modified",
    )
    use_target_range: BoolProperty(
        name="Target Range", description="Use only these frames of the target"
    )
    target_start: IntProperty(name="Start", default=1)
    target_end: IntProperty(name="End", default=250)

    preset: EnumProperty(
        name="Preset",
        items=PRESETS,
        default="WALK",
        description="Feature weights of the target's motion",
    )
    weights: FloatVectorProperty(
        name="Weights",
        size=3,
        min=0.0,
        max=1.0,
        default=(0.6, 0.2, 0.2),
        description="Weights of weight effort, motion span and motion density (sum 1)",
    )
    window: IntProperty(
        name="Window",
        default=0,
        min=0,
        description="ST-PCA window in analysis frames (0: the default, 2 s)",
    )
    analysis_fps: FloatProperty(
        name="Analysis Rate",
        default=30.0,
        min=1.0,
        max=240.0,
        description="Frames per second of the analysis",
    )
    use_tempo_range: BoolProperty(name="Tempo Range", description="Limit the source's tempo (BPM)")
    tempo_min: FloatProperty(name="Min BPM", default=60.0, min=1.0)
    tempo_max: FloatProperty(name="Max BPM", default=180.0, min=1.0)
    extend_beats: BoolProperty(
        name="Extend Beats",
        description="When the source has fewer beats than the target has feature points, "
        "continue its beats by its period",
    )
    method: EnumProperty(name="Method", items=METHODS, default="WARP")
    interpolation: EnumProperty(
        name="Time Map",
        items=TIME_MAPS,
        default="STEADY",
        description="How the warp's playback speed runs between the matched points",
    )
    seed: IntProperty(name="Seed", default=0, min=0, description="Seed of the GPDM sampler")
    output_name: StringProperty(
        name="Output Action",
        default="",
        description="Name of the new action (empty: the target action's name + .onbeat)",
    )
    add_markers: BoolProperty(
        name="Timeline Markers",
        default=True,
        description="Mark the beats (and the beats hit by a feature point) on the timeline",
    )


def register():
    bpy.utils.register_class(OnbeatSettings)
    bpy.types.Scene.onbeat = PointerProperty(type=OnbeatSettings)


def unregister():
    del bpy.types.Scene.onbeat
    bpy.utils.unregister_class(OnbeatSettings)
