#!/usr/bin/env python3
"""Packs the add-on as a Blender extension zip with the native wheel inside.

Usage: python scripts/build_extension.py WHEEL OUTDIR

Copies addon/ to a staging folder, puts WHEEL under wheels/, points the manifest's
``wheels`` at it, then validates and builds with Blender's own extension tool
(``blender_ext.py``, shipped inside the bpy wheel, so no Blender binary is needed).
Run it with a Python that has bpy installed. Prints the zip's path.
"""

import re
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]


def blender_ext():
    import bpy

    rel = Path("addons_core") / "bl_pkg" / "cli" / "blender_ext.py"
    scripts = bpy.utils.system_resource("SCRIPTS")
    candidates = [Path(scripts) / rel] if scripts else []
    candidates += [p / "scripts" / rel for p in Path(bpy.__file__).parents]
    for c in candidates:
        if c.is_file():
            return c
    sys.exit(f"build_extension: blender_ext.py not found near {bpy.__file__}")


def main():
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    wheel, outdir = Path(sys.argv[1]).resolve(), Path(sys.argv[2]).resolve()
    if not wheel.is_file():
        sys.exit(f"build_extension: {wheel}: no such wheel")
    outdir.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory() as tmp:
        build(wheel, outdir, Path(tmp) / "onbeat")


def build(wheel, outdir, stage):
    shutil.copytree(
        REPO / "addon",
        stage,
        ignore=shutil.ignore_patterns("__pycache__", "*.pyc", "wheels", "img"),
    )
    (stage / "wheels").mkdir()
    shutil.copy2(wheel, stage / "wheels" / wheel.name)
    manifest = stage / "blender_manifest.toml"
    text = manifest.read_text()
    text, n = re.subn(r"(?m)^wheels = \[.*\]$", f'wheels = ["./wheels/{wheel.name}"]', text)
    if n != 1:
        sys.exit("build_extension: the manifest has no single 'wheels = [...]' line")
    manifest.write_text(text)
    tool = blender_ext()
    for cmd in (
        ["validate", str(stage)],
        ["build", "--source-dir", str(stage), "--output-dir", str(outdir)],
    ):
        res = subprocess.run([sys.executable, str(tool), *cmd], capture_output=True, text=True)
        if res.returncode != 0:
            sys.exit(f"build_extension: blender_ext {cmd[0]} failed:\n{res.stdout}{res.stderr}")
    zips = sorted(outdir.glob("onbeat-*.zip"), key=lambda p: p.stat().st_mtime)
    if not zips:
        sys.exit(f"build_extension: no zip was written in {outdir}")
    print(zips[-1])


if __name__ == "__main__":
    main()
