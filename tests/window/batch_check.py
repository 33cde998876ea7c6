"""The headless batch's saved result, checked in a third real Blender (not pytest):

  blender -b batch.blend --python-exit-code 1 --python tests/window/batch_check.py -- REPORT.json

The result action is the one the report names, assigned to the target, kept on save with
the original.
"""

import json
import sys

import bpy

report = json.load(open(sys.argv[sys.argv.index("--") + 1]))
obj = bpy.data.objects[report["target"]["object"]]
action = obj.animation_data.action
assert action.name == report["action"] == "batch.onbeat", (action.name, report["action"])
assert action.use_fake_user and bpy.data.actions[report["target"]["action"]].use_fake_user
assert len(report["matches"]) >= 3 and report["output_frames"] > 0
assert report["tempo_bpm"] > 0
print("batch check: ok", action.name, report["output_frames"], "frames")
