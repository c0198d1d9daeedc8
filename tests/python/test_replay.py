"""Recorded RGB-D sequences from Python: occamview.Replay reads an exported episode as the CLI does,
and its replay is the episode's passive half."""

import json
import os

import numpy as np
import pytest

import occamview
from conftest import cli


def read(path):
    with open(path, "rb") as f:
        return f.read()


@pytest.fixture(scope="module")
def exported(room_dir, short_config_file, tmp_path_factory):
    base = tmp_path_factory.mktemp("export")
    cli("run", "--scene", room_dir, "--config", short_config_file, "--method", "occamview", "--set", "detector.type=segments",
        "-o", base / "run", "--export-frames", base / "frames", "-q")
    return base


def test_replay_reads_the_export_and_reproduces_the_episode(room_dir, short_config_file, exported, tmp_path):
    r = occamview.Replay(str(exported / "frames"))
    assert len(r) == 25
    assert r.notes == []
    f = r.frame(3)
    assert f["rgb"].shape == (170, 300, 3) and f["depth"].dtype == np.float32
    trajectory = np.loadtxt(exported / "run" / "trajectory.txt")
    assert np.allclose(f["T_W_C"][:3, 3], trajectory[3, 1:4], atol=1e-6)
    with pytest.raises(IndexError):
        r.frame(25)
    config = occamview.Config(file=str(short_config_file), set=["method=occamview", "detector.type=segments"])
    out = r.run(str(tmp_path / "replay"), config=config, scene=str(room_dir))
    assert out["frames"] == 25
    for name in ("map_f12.ply", "map_f25.ply", "objects.json", "planning.jsonl"):
        assert read(exported / "run" / name) == read(tmp_path / "replay" / name), name
    # The summary reads a replay like a run.
    assert "f25" in cli("summary", tmp_path / "replay").stdout


def test_replay_without_a_scene_and_bad_arguments(exported, tmp_path):
    r = occamview.Replay(str(exported / "frames"), every=5, max_frames=10)
    out = r.run(str(tmp_path / "p"), config={"budgets": [10]})
    assert out["frames"] == 10
    replay = json.loads((tmp_path / "p" / "replay.json").read_text())
    assert replay["planning_frames"] == [0, 5] and replay["evaluated"] is False
    assert os.path.exists(tmp_path / "p" / "map_f10.ply")
    with pytest.raises(ValueError, match="oracle reads the simulator"):
        r.run(str(tmp_path / "q"), config={"detector": {"type": "oracle"}})
    with pytest.raises(ValueError, match="not both"):
        occamview.Replay()
    with pytest.raises(ValueError, match="every must be > 0"):
        occamview.Replay(str(exported / "frames"), every=0)
    with pytest.raises(OSError):
        occamview.Replay(str(tmp_path / "nothing"))
