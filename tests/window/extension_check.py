"""The installed extension, as a user installed it, in a real Blender (not pytest).

Run by scripts/test-window under a HOME where only the extension zip was installed:

  blender -b --python-exit-code 1 --python tests/window/extension_check.py -- CMU_DIR

Its bundled wheel must be the onbeat_native that loads, and its operator must run on two
CMU clips: a new action, the original kept.
"""

import sys
from pathlib import Path

import bpy

cmu = Path(sys.argv[sys.argv.index("--") + 1])
import onbeat_native  # noqa: E402  (the extension's wheel, on Blender's path once enabled)

assert "/extensions/" in onbeat_native.__file__, onbeat_native.__file__
scene = bpy.context.scene
scene.render.fps = 60
bpy.ops.import_anim.bvh(filepath=str(cmu / "60_10_scaled.bvh"), use_fps_scale=False)
src = bpy.context.object
bpy.ops.import_anim.bvh(filepath=str(cmu / "131_01.bvh"), use_fps_scale=True)
tgt = bpy.context.object
original = tgt.animation_data.action
scene.onbeat.source_object, scene.onbeat.target_object = src, tgt
assert bpy.ops.anim.onbeat_transfer() == {"FINISHED"}
new = tgt.animation_data.action
assert new is not original and original.use_fake_user and new.use_fake_user, (new, original)
print("extension check: ok", onbeat_native.__file__, new.name)
