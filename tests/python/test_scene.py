"""Scenes, the simulator and the array conventions."""

import numpy as np
import pytest

import occamview
from conftest import cli


def test_scene_properties(room):
    assert room.bounds.shape == (2, 3) and room.bounds.dtype == np.float64
    assert np.all(room.bounds[1] > room.bounds[0])
    T = room.start_pose
    assert T.shape == (4, 4) and T.dtype == np.float64
    np.testing.assert_allclose(T[:3, :3] @ T[:3, :3].T, np.eye(3), atol=1e-6)
    assert np.all(T[3] == [0, 0, 0, 1])
    # The start pose is inside the bounds.
    assert np.all(T[:3, 3] > room.bounds[0]) and np.all(T[:3, 3] < room.bounds[1])
    objs = room.objects
    assert [o["id"] for o in objs] == list(range(len(objs)))
    assert any(not o["structural"] for o in objs) and any(o["structural"] for o in objs)
    for o in objs:
        assert set(o) >= {"id", "class", "structural", "aabb"}
        assert o["aabb"].shape == (2, 3)


def test_save_refuses_to_replace_other_files(room, tmp_path):
    d = tmp_path / "user_files"
    d.mkdir()
    (d / "notes.txt").write_text("mine")
    with pytest.raises(ValueError, match="not a scene directory"):
        room.save(str(d))
    assert (d / "notes.txt").read_text() == "mine"
    s = tmp_path / "scene"
    room.save(str(s))
    with pytest.raises(ValueError, match="--overwrite"):
        room.save(str(s))
    room.save(str(s), overwrite=True)
    assert occamview.Scene.load(str(s)).num_triangles == room.num_triangles


def test_render_equals_the_cli_pngs(room, room_dir, tmp_path):
    tum = occamview.pose_to_tum(room.start_pose)
    # A second pose, turned and moved, so the test is not only about the start pose.
    T = occamview.look_at(room.start_pose[:3, 3] + [0.3, -0.2, -0.4], np.array([0.4, 0.9, -0.3]))
    for k, pose_text in enumerate([tum, occamview.pose_to_tum(T)]):
        out = tmp_path / f"cli{k}"
        cli("render", "--scene", room_dir, "--pose", pose_text, "-o", out)
        f = occamview.Simulator(room).render(occamview.pose_from_tum(pose_text))
        assert f["rgb"].shape == (170, 300, 3) and f["rgb"].dtype == np.uint8
        assert f["depth"].dtype == np.float32 and f["instance"].dtype == np.int32
        assert np.array_equal(occamview.read_png(str(out / "rgb.png")), f["rgb"])
        assert np.array_equal(occamview.read_png(str(out / "depth.png"), bits=16), occamview.depth_to_millimetres(f["depth"]))
        assert np.array_equal(occamview.read_png(str(out / "instance.png"), bits=16).astype(np.int32) - 1, f["instance"])
        assert (f["depth"] > 0).mean() > 0.9  # a closed room: almost every ray hits


def test_render_batch_equals_single_renders(room):
    sim = occamview.Simulator(room, camera=occamview.Camera.from_hfov(64, 48, 70.0))
    poses = np.stack([room.start_pose, occamview.look_at(room.start_pose[:3, 3], np.array([0.0, 1.0, -0.2]))])
    batch = sim.render(poses)
    assert batch["rgb"].shape == (2, 48, 64, 3)
    for i in range(2):
        one = sim.render(poses[i])
        for k in ("rgb", "depth", "instance"):
            assert np.array_equal(batch[k][i], one[k])


def test_bad_shapes_and_dtypes_raise_value_error(room):
    sim = occamview.Simulator(room)
    with pytest.raises(ValueError, match=r"expected \(4,4\) float64, got \(4,4\) float32"):
        sim.render(np.eye(4, dtype=np.float32))
    with pytest.raises(ValueError, match=r"expected \(N,4,4\) float64, got \(2,3,4\) float64"):
        sim.render(np.zeros((2, 3, 4)))
    with pytest.raises(ValueError, match="not a rigid transform"):
        sim.render(np.diag([2.0, 1.0, 1.0, 1.0]))
    grid = {"states": np.zeros((4, 4, 4), np.uint8), "origin": np.zeros(3), "voxel_size": 0.1}
    cands = {"T_W_C": np.eye(4, dtype=np.float32), "ig_geo": np.ones(1)}
    with pytest.raises(ValueError, match=r"candidates.T_W_C: expected \(N,4,4\) float64, got \(4,4\) float32"):
        occamview.proxy_coverage(grid, None, cands, [])
    cands = {"T_W_C": np.eye(4)[None], "ig_geo": np.ones(2)}
    with pytest.raises(ValueError, match=r"ig_geo: expected \(1,\) float64, got \(2,\) float64"):
        occamview.proxy_coverage(grid, None, cands, [])
    bad_grid = dict(grid, states=np.full((4, 4, 4), 7, np.uint8))
    with pytest.raises(ValueError, match="value 7 is not 0..3"):
        occamview.proxy_coverage(bad_grid, None, {"T_W_C": np.eye(4)[None], "ig_geo": np.ones(1)}, [])


def test_config_round_trip_and_cli_errors():
    c = occamview.Config({"method": "occamview", "occamview": {"lambda": 0.7}}, set=["mapper.iterations=7"])
    d = c.to_dict()
    assert d["method"] == "occamview" and d["occamview"]["lambda"] == 0.7 and d["mapper"]["iterations"] == 7
    assert occamview.Config(d) == c
    assert occamview.Config(yaml=c.to_yaml()) == c
    assert occamview.Config() != c
    # Unknown keys and bad values: the CLI's error text.
    for setting in ["nope=1", "mapper.iterations=x", "method=nonsense"]:
        r = cli("run", "--set", setting, "--print-config", check=False)
        assert r.returncode != 0
        cli_message = r.stderr.strip().removeprefix("occamview: error: ")
        with pytest.raises(ValueError) as e:
            occamview.Config(set=[setting]).validate()
        assert str(e.value) == cli_message
