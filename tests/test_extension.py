"""The extension zip: built and validated by Blender's own tool (scripts/build_extension.py,
run by scripts/test-blender), then installed under a temporary HOME and run."""

import os
import subprocess
import sys
import textwrap
import zipfile
from pathlib import Path

import pytest
from conftest import CMU


def extension_zip():
    path = os.environ.get("ONBEAT_EXTENSION_ZIP")
    if not path:
        if os.environ.get("ONBEAT_REQUIRE_NATIVE"):
            pytest.fail("ONBEAT_EXTENSION_ZIP is not set (scripts/test-blender builds the zip)")
        pytest.skip("ONBEAT_EXTENSION_ZIP is not set (scripts/test-blender builds the zip)")
    return Path(path)


def test_zip_contents():
    z = zipfile.ZipFile(extension_zip())
    names = set(z.namelist())
    assert "blender_manifest.toml" in names and "__init__.py" in names
    wheels = [n for n in names if n.startswith("wheels/") and n.endswith(".whl")]
    assert len(wheels) == 1 and "abi3" in wheels[0]
    manifest = z.read("blender_manifest.toml").decode()
    assert wheels[0] in manifest


INSTALL_AND_RUN = textwrap.dedent("""
    import sys, bpy, addon_utils
    zip_path, source, target = sys.argv[1:4]
    bpy.ops.wm.read_factory_settings(use_empty=True)
    bpy.ops.extensions.package_install_files(
        filepath=zip_path, repo="user_default", enable_on_install=True
    )
    import bl_ext.user_default.onbeat as ext
    import onbeat_native
    print("NATIVE", onbeat_native.__file__)
    addon_utils.enable("io_anim_bvh", default_set=True)
    scene = bpy.context.scene
    scene.render.fps = 60
    bpy.ops.import_anim.bvh(filepath=source, use_fps_scale=False)
    src = bpy.context.object
    bpy.ops.import_anim.bvh(filepath=target, use_fps_scale=True)
    tgt = bpy.context.object
    scene.onbeat.source_object = src
    scene.onbeat.target_object = tgt
    print("RESULT", bpy.ops.anim.onbeat_transfer(), tgt.animation_data.action.name)
    sys.stdout.flush()
""")


def test_installs_and_runs_under_temporary_home(tmp_path):
    zip_path = extension_zip()
    home = tmp_path / "home"
    home.mkdir()
    env = {k: v for k, v in os.environ.items() if not k.startswith("BLENDER_")}
    env["HOME"] = str(home)
    env.pop("PYTHONPATH", None)
    script = tmp_path / "run.py"
    script.write_text(INSTALL_AND_RUN)
    res = subprocess.run(
        [
            sys.executable,
            str(script),
            str(zip_path),
            str(CMU / "60_10_scaled.bvh"),
            str(CMU / "002_01.bvh"),
        ],
        capture_output=True,
        text=True,
        env=env,
        cwd=tmp_path,
        timeout=600,
    )
    out = res.stdout
    assert "RESULT {'FINISHED'} 002_01.onbeat" in out, out[-3000:] + res.stderr[-3000:]
    installed = list(home.rglob("extensions/user_default/onbeat/blender_manifest.toml"))
    assert installed, "the extension was not installed under the temporary HOME"
    assert list(home.rglob("onbeat_native*")), "the extension's wheel was not installed"
