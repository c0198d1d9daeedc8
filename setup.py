"""Builds the extension module `occamview._occamview` with the project's CMake (pyproject.toml).

The C++ libraries are compiled into the module (static), so the wheel needs only the Debian
runtime libraries the CLI needs. The protocols and the viewer script are copied into the package
(occamview/share/occamview/), where the module finds them. The build tree is build-pip/ beside
this file (OCCAMVIEW_PIP_BUILD_DIR overrides it); ccache, when installed, shares objects with the
other build trees.
"""

import os
import shutil
import subprocess
import sys
from pathlib import Path

from setuptools import Extension, setup
from setuptools.command.build_ext import build_ext

ROOT = Path(__file__).resolve().parent


class CMakeExtension(Extension):
    def __init__(self, name):
        super().__init__(name, sources=[])


class CMakeBuild(build_ext):
    def build_extension(self, ext):
        build_dir = Path(os.environ.get("OCCAMVIEW_PIP_BUILD_DIR", ROOT / "build-pip"))
        build_dir.mkdir(parents=True, exist_ok=True)
        if not (build_dir / "build.ninja").exists():
            subprocess.run(
                ["cmake", "-S", str(ROOT), "-B", str(build_dir), "-G", "Ninja", "-DCMAKE_BUILD_TYPE=RelWithDebInfo",
                 "-DOCCAMVIEW_BUILD_TESTS=OFF", "-DOCCAMVIEW_BUILD_BENCH=OFF",
                 f"-DPython_EXECUTABLE={sys.executable}"],
                check=True)
        targets = ["_occamview"]
        if (ROOT / "viewer" / "node_modules" / ".bin" / "esbuild").exists():
            targets.append("occamview_viewer_bundle")
        subprocess.run(["ninja", "-C", str(build_dir), *targets], check=True)
        built = next((build_dir / "python" / "occamview").glob("_occamview*.so"))
        target = Path(self.get_ext_fullpath(ext.name))
        target.parent.mkdir(parents=True, exist_ok=True)
        shutil.copyfile(built, target)
        # Unneeded debug sections make the module ten times larger.
        subprocess.run(["strip", "--strip-debug", str(target)], check=True)
        share = target.parent / "share" / "occamview"
        shutil.rmtree(share, ignore_errors=True)
        (share / "protocols").mkdir(parents=True)
        for p in sorted((ROOT / "protocols").glob("*.yaml")):
            shutil.copyfile(p, share / "protocols" / p.name)
        bundle = build_dir / "viewer" / "viewer.js"
        if bundle.exists():
            (share / "viewer").mkdir()
            shutil.copyfile(bundle, share / "viewer" / "viewer.js")


# setuptools' own work files go under build-pip/ too, not into the source tree or the CMake build/.
(ROOT / "build-pip").mkdir(exist_ok=True)
setup(ext_modules=[CMakeExtension("occamview._occamview")], cmdclass={"build_ext": CMakeBuild},
      options={"build": {"build_base": "build-pip/setuptools"}, "egg_info": {"egg_base": "build-pip"}})
