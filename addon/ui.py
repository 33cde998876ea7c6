"""The "onbeat" sidebar tab, in the 3D View and in the Dope Sheet."""

import bpy

from . import job


def _draw(layout, context):
    p = context.scene.onbeat
    col = layout.column(align=True)
    col.label(text="Rhythm (source)")
    col.prop(p, "source_object", text="")
    col.prop(p, "source_action", text="")
    row = col.row(align=True)
    row.prop(p, "use_source_range", text="Range")
    sub = row.row(align=True)
    sub.active = p.use_source_range
    sub.prop(p, "source_start", text="")
    sub.prop(p, "source_end", text="")

    col = layout.column(align=True)
    col.label(text="Motion (target)")
    col.prop(p, "target_object", text="")
    col.prop(p, "target_action", text="")
    row = col.row(align=True)
    row.prop(p, "use_target_range", text="Range")
    sub = row.row(align=True)
    sub.active = p.use_target_range
    sub.prop(p, "target_start", text="")
    sub.prop(p, "target_end", text="")

    col = layout.column()
    col.prop(p, "preset")
    if p.preset == "CUSTOM":
        col.prop(p, "weights")
    col.prop(p, "method")
    if p.method == "GPDM":
        col.prop(p, "seed")
    else:
        col.prop(p, "interpolation")
    col.prop(p, "output_name")
    col.prop(p, "add_markers")

    box = layout.box()
    box.label(text="Analysis")
    box.prop(p, "window")
    box.prop(p, "analysis_fps")
    row = box.row(align=True)
    row.prop(p, "use_tempo_range", text="Tempo")
    sub = row.row(align=True)
    sub.active = p.use_tempo_range
    sub.prop(p, "tempo_min", text="")
    sub.prop(p, "tempo_max", text="")
    box.prop(p, "extend_beats")

    why = job.missing(job.Settings.from_props(p))
    if why:
        layout.label(text=why, icon="INFO")
    layout.operator("anim.onbeat_transfer", icon="PLAY")


class VIEW3D_PT_onbeat(bpy.types.Panel):
    bl_label = "onbeat"
    bl_space_type = "VIEW_3D"
    bl_region_type = "UI"
    bl_category = "onbeat"

    def draw(self, context):
        _draw(self.layout, context)


class DOPESHEET_PT_onbeat(bpy.types.Panel):
    bl_label = "onbeat"
    bl_space_type = "DOPESHEET_EDITOR"
    bl_region_type = "UI"
    bl_category = "onbeat"

    def draw(self, context):
        _draw(self.layout, context)


classes = (VIEW3D_PT_onbeat, DOPESHEET_PT_onbeat)


def register():
    for c in classes:
        bpy.utils.register_class(c)


def unregister():
    for c in reversed(classes):
        bpy.utils.unregister_class(c)
