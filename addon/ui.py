"""The "onbeat" sidebar tab (3D View, Dope Sheet, Graph Editor): the rigs and the button
first, then collapsible sub-panels for the last run (once there is one), the settings, the
output and the analysis. Labels sit left of their fields (property split) so that nothing
is cut at the default sidebar width. :func:`draw_run_options` also draws the redo panel
(F9).
"""

import bpy

from . import compat, job


def _range(layout, p, role):
    """The frame range as a checkbox and two labelled rows: side by side, the sidebar's
    default width cut both labels off and left two bare numbers."""
    layout.prop(p, f"use_{role}_range", text="Frame Range")
    col = layout.column(align=True)
    col.active = getattr(p, f"use_{role}_range")
    col.prop(p, f"{role}_start", text="Start")
    col.prop(p, f"{role}_end", text="End")


def _sound_strip(layout, p, scene):
    """The strip field, and which strip an empty field means (the first sound strip: a
    bare empty field left the user guessing)."""
    ed = scene.sequence_editor if scene is not None else None
    strips = compat.sound_strips(scene) if scene is not None else []
    if ed is None or not strips:
        layout.label(text="The sequencer has no sound strip", icon="INFO")
        return
    col = layout.column()
    col.prop_search(p, "sound_strip", ed, compat.all_strips_attr(), icon="SOUND")
    if not p.sound_strip:
        # Under the field, as the property split places it.
        hint = col.split(factor=0.4)
        hint.active = False
        hint.label(text="")
        hint.label(text=f"Uses '{strips[0].name}' (the first)")


def draw_beats(layout, p, scene):
    """Where the beats come from (all but the source armature, which only the panel
    can point at), and the edits that apply to every source."""
    layout.prop(p, "beats_from")
    kind = p.beats_from
    if kind == "DANCE":
        layout.prop(p, "dance_music")
    if kind == "MUSIC" or (kind == "DANCE" and p.dance_music):
        layout.prop(p, "music_from", expand=True)
        if p.music_from == "STRIP":
            _sound_strip(layout, p, scene)
        else:
            layout.prop(p, "music_file")
    elif kind == "BEATS_FILE":
        layout.prop(p, "beats_file")
    elif kind == "BPM":
        layout.prop(p, "bpm")
        layout.prop(p, "bpm_offset")
    elif kind == "MARKERS":
        layout.prop(p, "marker_prefix", placeholder="All markers")
    layout.prop(p, "beat_every")
    layout.prop(p, "nudge")


def draw_settings(layout, p):
    layout.prop(p, "preset")
    if p.preset == "CUSTOM":
        col = layout.column(align=True, heading="Weights")
        col.prop(p, "weight_effort")
        col.prop(p, "weight_span")
        col.prop(p, "weight_density")
    layout.prop(p, "length")
    if p.length == "FRAMES":
        layout.prop(p, "length_frames")
    if p.length != "TARGET":
        layout.prop(p, "continue_with")
    layout.prop(p, "match_cost")
    if p.match_cost == "PACE":
        col = layout.column(align=True, heading="Speed")
        col.prop(p, "min_speed")
        col.prop(p, "max_speed")
    layout.prop(p, "method")
    if p.method == "GPDM":
        layout.prop(p, "seed")
    else:
        layout.prop(p, "interpolation")


def draw_output(layout, p):
    layout.prop(p, "keys")
    layout.prop(p, "result")
    layout.prop(p, "rerun")
    layout.prop(p, "output_name", placeholder="<action>.onbeat")
    layout.prop(p, "markers")


def draw_analysis(layout, p):
    row = layout.row(align=True, heading="Window")
    row.prop(p, "use_window", text="")
    sub = row.row(align=True)
    sub.active = p.use_window
    sub.prop(p, "window", text="Frames" if p.use_window else "Auto (2 s)")
    layout.prop(p, "analysis_fps", text="Analysis Rate (fps)")
    row = layout.row(align=True, heading="Tempo (BPM)")
    row.prop(p, "use_tempo_range", text="")
    sub = row.row(align=True)
    sub.active = p.use_tempo_range
    sub.prop(p, "tempo_min", text="Min")
    sub.prop(p, "tempo_max", text="Max")
    layout.prop(p, "extend_beats")


def draw_run_options(layout, p, scene=None):
    """Every setting a run can be adjusted by (the redo panel)."""
    layout.use_property_split = True
    layout.use_property_decorate = False
    draw_beats(layout.column(), p, scene)
    for draw in (draw_settings, draw_output, draw_analysis):
        draw(layout.column(), p)
    _range(layout.column(), p, "source")
    _range(layout.column(), p, "target")


class _Sidebar:
    bl_region_type = "UI"
    bl_category = "onbeat"


class _Main(_Sidebar):
    bl_label = "onbeat"

    def draw(self, context):
        p = context.scene.onbeat
        layout = self.layout
        layout.use_property_split = True
        layout.use_property_decorate = False
        col = layout.column()
        col.label(text="Rhythm (Source)")
        draw_beats(col, p, context.scene)
        if p.beats_from == "DANCE":
            col.prop(p, "source_object", text="Armature")
            col.prop(p, "source_action", text="Action")
            _range(col, p, "source")
        col = layout.column()
        col.label(text="Motion (Target)")
        col.prop(p, "target_object", text="Armature")
        col.prop(p, "target_action", text="Action")
        _range(col, p, "target")
        why = job.missing(job.Settings.from_props(p), context.scene)
        if why:
            layout.label(text=why[0].upper() + why[1:], icon="INFO")
        layout.operator("anim.onbeat_transfer", icon="MOD_TIME")


class _Sub(_Sidebar):
    bl_options = {"DEFAULT_CLOSED"}
    draw_body = None

    def draw(self, context):
        self.layout.use_property_split = True
        self.layout.use_property_decorate = False
        type(self).draw_body(self.layout, context.scene.onbeat)


class _Settings(_Sub):
    bl_label = "Settings"
    bl_options = set()
    draw_body = staticmethod(draw_settings)


class _Output(_Sub):
    bl_label = "Output"
    draw_body = staticmethod(draw_output)


class _Analysis(_Sub):
    bl_label = "Analysis"
    draw_body = staticmethod(draw_analysis)


class _LastRun(_Sidebar):
    bl_label = "Last Run"

    @classmethod
    def poll(cls, context):
        p = getattr(context.scene, "onbeat", None)
        return p is not None and p.result_action is not None

    def draw(self, context):
        p = context.scene.onbeat
        col = self.layout.column(align=True)
        col.label(text=f"Action: {p.result_action.name}", icon="ACTION")
        if p.result_object is not None:
            col.label(text=f"On: {p.result_object.name}", icon="ARMATURE_DATA")
        col.label(text=f"Tempo: {p.result_tempo:.0f} BPM, {p.result_beats} beats")
        if p.result_level:
            col.label(text=f"Level: {p.result_level}")
        if p.result_next_level:
            col.operator("anim.onbeat_use_level", text=f"Use {p.result_next_level}", icon="TIME")
        col.label(text=f"On beats: {p.result_matches} of {p.result_points} key moments")
        if p.result_length:
            col.label(text=f"Length: {p.result_length}")
        if p.result_speed:
            spread, _, inside = p.result_speed.partition("; ")
            col.label(text=f"Speed: {spread}")
            if inside:
                col.label(text=f"    {inside}")
        if p.result_music:
            col.label(text=f"Dance: {p.result_music}")
        col.label(text=f"Keys: {p.result_keys}")
        row = self.layout.row(align=True)
        row.operator("anim.onbeat_show", text="Result", icon="ACTION").original = False
        row.operator("anim.onbeat_show", text="Original", icon="LOOP_BACK").original = True
        self.layout.operator("anim.onbeat_clear_markers", icon="MARKER")


SPACES = {"VIEW_3D": "VIEW3D", "DOPESHEET_EDITOR": "DOPESHEET", "GRAPH_EDITOR": "GRAPH"}


def _classes():
    made = []
    for space, prefix in SPACES.items():
        main_id = f"{prefix}_PT_onbeat"
        made.append(type(main_id, (_Main, bpy.types.Panel), {"bl_space_type": space}))
        # Last Run right under the button: after a run it is what the user looks at.
        for base in (_LastRun, _Settings, _Output, _Analysis):
            name = f"{prefix}_PT_onbeat_{base.bl_label.lower().replace(' ', '_')}"
            made.append(
                type(
                    name,
                    (base, bpy.types.Panel),
                    {"bl_space_type": space, "bl_parent_id": main_id},
                )
            )
    return tuple(made)


classes = _classes()


register, unregister = bpy.utils.register_classes_factory(classes)
