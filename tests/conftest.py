"""Test harness: real Blender through the bpy module from PyPI.

Every test starts from Blender's factory settings (empty scene) with the BVH importer
enabled and the add-on (the repository's addon/ folder, loaded as the package
``onbeat_addon``) registered. The CMU clips are read from the ``cmu`` directory of the
development data: $ONBEAT_DATA if set, else ../shared/data beside the repository.
"""

import importlib.util
import os
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
#: The development data: $ONBEAT_DATA if set, else ../shared/data beside the repository
#: (as the Rust tests find it, through onbeat-testdata).
DATA = Path(os.environ.get("ONBEAT_DATA") or ROOT.parent / "shared" / "data").resolve()
CMU = DATA / "cmu"
ADDON = ROOT / "addon"

bpy = pytest.importorskip("bpy")
import addon_utils  # noqa: E402  (bpy must come first)


def load_addon():
    """The add-on as a package named ``onbeat_addon`` (its relative imports need one)."""
    if "onbeat_addon" in sys.modules:
        return sys.modules["onbeat_addon"]
    spec = importlib.util.spec_from_file_location(
        "onbeat_addon", ADDON / "__init__.py", submodule_search_locations=[str(ADDON)]
    )
    module = importlib.util.module_from_spec(spec)
    sys.modules["onbeat_addon"] = module
    spec.loader.exec_module(module)
    return module


@pytest.fixture
def addon():
    """A factory-fresh empty scene with the add-on registered; unregistered after."""
    bpy.ops.wm.read_factory_settings(use_empty=True)
    addon_utils.enable("io_anim_bvh", default_set=True)
    module = load_addon()
    module.register()
    yield module
    module.unregister()


def import_bvh(name, fps_scale=True, scene_fps=60):
    """Imports CMU/NAME ($ONBEAT_DATA or ../shared/data) with Blender's BVH importer at
    ``scene_fps`` and returns the armature. ``fps_scale`` maps the file's frame time onto
    the scene's rate; the salsa files' headers lie (120 for 60 fps data), so they come in
    unscaled at 60."""
    scene = bpy.context.scene
    scene.render.fps = scene_fps
    scene.render.fps_base = 1.0
    path = CMU / name
    if not path.exists():
        pytest.skip(f"CMU data not found: {path}")
    bpy.ops.import_anim.bvh(filepath=str(path), use_fps_scale=fps_scale)
    return bpy.context.object


def native_or_skip():
    try:
        import onbeat_native
    except ImportError:
        if os.environ.get("ONBEAT_REQUIRE_NATIVE"):
            raise
        pytest.skip("onbeat_native is not installed (scripts/test-blender builds it)")
    return onbeat_native
