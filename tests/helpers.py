"""Helpers shared by the Blender tests: a scene with a source and a target, F-curve
snapshots, and sampling an armature's world positions through the add-on's reader."""

import numpy as np
from conftest import bpy, import_bvh


def scene_with(source="60_10_scaled.bvh", target="131_01.bvh"):
    """60 fps scene: the salsa source (60 fps data, its header says 120: imported
    unscaled) and a target imported at its own header rate."""
    src = import_bvh(source, fps_scale=False, scene_fps=60)
    tgt = import_bvh(target, fps_scale=True, scene_fps=60)
    p = bpy.context.scene.onbeat
    p.source_object = src
    p.target_object = tgt
    return src, tgt


def fcurve_snapshot(action, obj):
    """Every key of every F-curve of ``action`` (data path, index) -> (n, 2) array."""
    from onbeat_addon import compat

    snap = {}
    for fc in compat.action_fcurves(action, obj):
        co = np.empty(2 * len(fc.keyframe_points))
        fc.keyframe_points.foreach_get("co", co)
        snap[(fc.data_path, fc.array_index)] = co.reshape(-1, 2)
    return snap


def world_positions(obj, action, frames):
    """World-space heads of the analysis bones of ``obj`` animated by ``action``."""
    from onbeat_addon import blender_io

    bones, root = blender_io.analysis_bones(obj)
    track = blender_io.Track(obj, action, frames, bones)
    blender_io.FrameSampler(bpy.context.scene, [track]).run()
    return track.positions, root


def bone_names(obj):
    """Names of the analysis bones (the analysis recognises feet and hands by name)."""
    from onbeat_addon import blender_io

    bones, _ = blender_io.analysis_bones(obj)
    return [obj.pose.bones[i].name for i in bones]
