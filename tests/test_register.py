"""Registration: the panels, the operator and the settings exist, and the operator says
what is missing before anything is chosen."""

from conftest import bpy


def test_registered(addon):
    assert hasattr(bpy.types, "VIEW3D_PT_onbeat") and hasattr(bpy.types, "DOPESHEET_PT_onbeat")
    assert bpy.types.VIEW3D_PT_onbeat.bl_category == "onbeat"
    op = bpy.types.ANIM_OT_onbeat_transfer
    assert op.bl_idname == "anim.onbeat_transfer" and {"REGISTER", "UNDO"} <= set(op.bl_options)
    p = bpy.context.scene.onbeat
    assert p.method == "WARP" and p.markers == "BEATS" and p.keys == "RETIME"
    settings = addon.job.Settings.from_props(p)
    assert addon.job.missing(settings) == "choose a source armature"
    assert not bpy.ops.anim.onbeat_transfer.poll()


def test_unregister_removes_everything(addon):
    addon.unregister()
    try:
        assert not hasattr(bpy.types.Scene, "onbeat")
        assert not hasattr(bpy.types, "VIEW3D_PT_onbeat")
    finally:
        addon.register()
