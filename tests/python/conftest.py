"""Shared fixtures: the built module on sys.path, the CLI binary, one small room and a short config."""

import os
import pathlib
import subprocess
import atexit
import shutil
import sys
import tempfile

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]
BUILD = pathlib.Path(os.environ.get("OCCAMVIEW_BUILD_DIR", ROOT / "build"))
sys.path.insert(0, str(BUILD / "python"))

import occamview  # noqa: E402

CLI = BUILD / "apps" / "occamview" / "occamview"

# The evaluation cache of these tests (the module's and the CLI's) in a directory of their own,
# never the user's.
os.environ["XDG_CACHE_HOME"] = tempfile.mkdtemp(prefix="occamview-pytest-cache-")
atexit.register(shutil.rmtree, os.environ["XDG_CACHE_HOME"], True)

# Short episodes: 25 frames (two or three planning steps), a light evaluation.
SHORT_CONFIG = """\
budgets: [12, 25]
grid: {surface_dist_m: 0.5}
eval: {gt_density_per_m2: 0, gt_points: 20000, render_views: 2}
"""


def cli(*args, check=True):
    """Runs the occamview CLI; returns the CompletedProcess (text)."""
    return subprocess.run([str(CLI), *map(str, args)], capture_output=True, text=True, check=check)


@pytest.fixture(scope="session")
def room_dir(tmp_path_factory):
    """Studio's bedroom as a native scene directory, imported through the Python API."""
    d = tmp_path_factory.mktemp("scene") / "studio_bedroom"
    occamview.Scene.import_sh3d("Studio", room="Bedroom").save(str(d))
    return d


@pytest.fixture(scope="session")
def room(room_dir):
    return occamview.Scene.load(str(room_dir))


@pytest.fixture(scope="session")
def short_config_file(tmp_path_factory):
    p = tmp_path_factory.mktemp("config") / "short.yaml"
    p.write_text(SHORT_CONFIG)
    return p
