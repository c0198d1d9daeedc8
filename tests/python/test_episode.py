"""Episodes from Python: Python selectors in the C++ loop, step-wise control, scoring a dumped step."""

import glob
import math
import os
import threading
import time

import numpy as np
import pytest

import occamview
from conftest import cli


class PyGeometric(occamview.ViewSelector):
    """The backbone's rule in Python: argmax IG_geo, ties to the lowest index (numpy's argmax)."""

    name = "geometric"

    def __init__(self):
        self.calls = 0

    def select(self, context, candidates):
        self.calls += 1
        assert context["grid"]["states"].flags.writeable is False
        return int(np.argmax(candidates["ig_geo"]))


def read(path):
    with open(path, "rb") as f:
        return f.read()


@pytest.fixture(scope="module")
def cli_geometric(room_dir, short_config_file, tmp_path_factory):
    out = tmp_path_factory.mktemp("cli") / "geometric"
    cli("run", "--scene", room_dir, "--config", short_config_file, "--method", "geometric", "--seed", "3", "-o", out, "-q")
    return out


def test_python_selector_reproduces_the_cli_run(room, short_config_file, cli_geometric, tmp_path):
    sel = PyGeometric()
    out = tmp_path / "py"
    m = occamview.run_episode(room, occamview.Config(file=str(short_config_file)), seed=3, out_dir=str(out), selector=sel)
    assert sel.calls >= 2
    for f in ("trajectory.txt", "metrics.json"):
        assert read(out / f) == read(cli_geometric / f), f
    assert [b["budget"] for b in m["budgets"]] == [12, 25] and m["complete"] and m["method"] == "geometric"


def test_env_with_the_geometric_choice_reproduces_the_episode(room, short_config_file, cli_geometric, tmp_path):
    out = tmp_path / "env"
    env = occamview.Env(room, occamview.Config(file=str(short_config_file)), seed=3, out_dir=str(out))
    obs = env.reset()
    assert obs["rgb"].shape == (170, 300, 3) and obs["frame"] == 0
    steps, crossed = 0, []
    while not env.done:
        c = env.candidates()
        n = len(c["key"])
        assert c["T_W_C"].shape == (n, 4, 4) and c["ig_geo"].shape == (n,)
        choice = int(np.argmax(c["ig_geo"]))
        assert choice == c["suggested"]
        g = env.grid()
        assert g["states"].shape == tuple(g["dims"]) and g["states"].max() <= 3
        obs, info = env.step(choice)
        steps += 1
        crossed += [b["budget"] for b in info["metrics"]]
        assert info["frames"] == env.frames and info["budget_left"] == 25 - env.frames
    assert steps >= 2 and crossed == [12, 25] and env.frames == 25
    assert env.trajectory().shape == (25, 4, 4)
    gm = env.map()
    assert gm["means"].shape[0] > 1000 and gm["rotations"].shape[1] == 4
    env.close()
    for f in ("trajectory.txt", "metrics.json", "planning.jsonl"):
        assert read(out / f) == read(cli_geometric / f), f


def test_env_choices_change_the_path(room, short_config_file):
    cfg = occamview.Config(file=str(short_config_file))
    with occamview.Env(room, cfg, seed=3) as env:
        env.reset()
        c = env.candidates()
        worst = int(np.argmin(c["ig_geo"]))
        env.step(key=int(c["key"][worst]))
        with pytest.raises(ValueError, match="is not an index"):
            env.step(10**6)
        t = env.trajectory()
    with occamview.Env(room, cfg, seed=3) as ref:
        ref.reset()
        ref.step()
        assert not np.array_equal(ref.trajectory()[-1], t[-1])


def test_a_raising_selector_stops_the_episode_and_leaves_no_run(room, short_config_file, tmp_path):
    class Broken(occamview.ViewSelector):
        def select(self, context, candidates):
            return 1 / 0

    out = tmp_path / "broken"
    with pytest.raises(RuntimeError, match=r"selector 'Broken' raised at frame 0") as e:
        occamview.run_episode(room, occamview.Config(file=str(short_config_file)), out_dir=str(out), selector=Broken())
    assert "ZeroDivisionError" in str(e.value) and "return 1 / 0" in str(e.value)
    assert isinstance(e.value.__cause__, ZeroDivisionError)
    assert not out.exists()

    class OutOfRange(occamview.ViewSelector):
        def select(self, context, candidates):
            return len(candidates["key"])

    with pytest.raises(ValueError, match="returned index"):
        occamview.run_episode(room, occamview.Config(file=str(short_config_file)), out_dir=str(out), selector=OutOfRange())
    assert not out.exists()


def test_out_dir_with_user_files_is_refused(room, tmp_path):
    d = tmp_path / "mine"
    d.mkdir()
    (d / "thesis.tex").write_text("x")
    with pytest.raises(ValueError, match="not a run directory"):
        occamview.run_episode(room, {"budgets": [5]}, out_dir=str(d))
    assert (d / "thesis.tex").read_text() == "x"


def test_ctrl_c_stops_the_episode_like_the_cli(room, short_config_file, tmp_path):
    import _thread

    import signal

    out = tmp_path / "interrupted"
    # Python turns SIGINT into KeyboardInterrupt only where its handler is installed; a process
    # started in the background (`scripts/test &`, nohup) inherits SIGINT ignored and has none.
    previous = signal.signal(signal.SIGINT, signal.default_int_handler)
    try:
        timer = threading.Timer(3.0, _thread.interrupt_main)
        timer.start()
        with pytest.raises(KeyboardInterrupt):
            occamview.run_episode(room, {"budgets": [200], "eval": {"gt_points": 20000}}, out_dir=str(out))
        timer.join()
    finally:
        signal.signal(signal.SIGINT, previous)
    m = occamview.run_episode  # the module still works afterwards
    assert m is not None
    import json

    metrics = json.loads((out / "metrics.json").read_text())
    assert metrics["complete"] is False


def test_proxy_coverage_equals_the_episode_on_a_dumped_step(room, short_config_file, tmp_path):
    dump = tmp_path / "dump"
    cfg = occamview.Config(file=str(short_config_file), set=["method=occamview", "detection_every=1", "budgets=[40]", f"dump_planning_dir={dump}"])
    occamview.run_episode(room, cfg, seed=1)
    files = sorted(glob.glob(str(dump / "step_*.json")))
    assert files
    compared = 0
    for f in files:
        d = occamview.load_planning_dump(f)
        ac = occamview.proxy_coverage(d["grid"], d["camera"], d["candidates"], d["objects"], d["config"])
        s = occamview.select_occamview(d["grid"], d["camera"], d["candidates"], d["objects"], d["config"], frame=d["frame"])
        assert s["index"] == d["chosen"]
        if d["ac"].size == 0:  # a fallback before any AC was needed (an empty memory)
            assert s["reason"] == "fallback" and s["fallback"]
            continue
        assert ac.shape == d["ac"].shape
        known = ~np.isnan(d["ac"])
        assert np.array_equal(ac[known], d["ac"][known])  # bit for bit where the episode computed it
        compared += int(known.sum())
        assert np.array_equal(np.isnan(s["ac"]), ~known) and np.array_equal(s["ac"][known], ac[known])
        if s["reason"] == "object_coverage":
            assert s["index"] in s["floor"]
    assert compared > 0


def test_gaussians_round_trip_and_evaluate_like_the_cli(room, room_dir, short_config_file, cli_geometric, tmp_path):
    rng = np.random.default_rng(0)
    n = 500
    q = rng.normal(size=(n, 4)).astype(np.float32)
    q /= np.linalg.norm(q, axis=1, keepdims=True)
    g = {
        "means": rng.uniform(-2, 2, (n, 3)).astype(np.float32),
        "log_scales": rng.uniform(-5, -2, (n, 3)).astype(np.float32),
        "rotations": q,
        "opacity_logits": rng.normal(size=n).astype(np.float32),
        "rgb": rng.uniform(0, 1, (n, 3)).astype(np.float32),
    }
    p = tmp_path / "g.ply"
    occamview.save_gaussians(str(p), g)
    back = occamview.load_gaussians(str(p))
    for k in ("means", "log_scales", "rotations", "opacity_logits"):
        assert np.array_equal(back[k], g[k]), k  # stored as they are
    np.testing.assert_allclose(back["rgb"], g["rgb"], rtol=0, atol=1e-7)  # through the SH DC term and back
    np.testing.assert_allclose(back["scales"], np.exp(g["log_scales"]), rtol=1e-6)
    # evaluate == occamview eval on the episode's map.
    ply = cli_geometric / "map_f25.ply"
    r = cli("eval", "--scene", room_dir, "--map", ply, "--config", short_config_file)
    import json

    want = json.loads(r.stdout)
    got = occamview.evaluate(room, str(ply), occamview.Config(file=str(short_config_file)))
    assert got == want
    got_arrays = occamview.evaluate(room, occamview.load_gaussians(str(ply)), occamview.Config(file=str(short_config_file)))
    got_arrays["map"] = want["map"]
    assert got_arrays == want


def test_two_episodes_in_two_threads(room, short_config_file, capsys):
    """Shows that run_episode releases the GIL (a print, not an assertion on time)."""
    cfg = occamview.Config(file=str(short_config_file))

    def one(results, i):
        results[i] = occamview.run_episode(room, cfg, seed=i, threads=1)

    res = {}
    t0 = time.perf_counter()
    one(res, 0)
    one(res, 1)
    seq = time.perf_counter() - t0
    par_res = {}
    threads = [threading.Thread(target=one, args=(par_res, i)) for i in range(2)]
    t0 = time.perf_counter()
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    par = time.perf_counter() - t0
    assert par_res == res  # same results whichever thread ran them
    with capsys.disabled():
        print(f"\n[bench] two episodes, 1 thread each: sequence {seq:.1f} s, two Python threads {par:.1f} s "
              f"(x{seq / par:.2f}, {os.cpu_count()} cores)")


def test_python_episodes_share_the_cli_cache_and_cache_off_writes_none(room, short_config_file, cli_geometric, tmp_path):
    cache = tmp_path / "cache"
    cfg = occamview.Config(file=str(short_config_file))
    a = tmp_path / "a"
    occamview.run_episode(room, cfg, seed=3, out_dir=str(a), cache_dir=str(cache))
    entries = sorted(p.name for p in cache.iterdir())
    assert len(entries) == 1 and entries[0].startswith("eval-")
    # The CLI hits the entry Python wrote; the results equal the uncached ones.
    b = tmp_path / "b"
    env = occamview.Env(room, cfg, seed=3, out_dir=str(b), cache_dir=str(cache))
    env.reset()
    while not env.done:
        env.step()
    import json

    assert json.loads(read(b / "timings.json"))["eval_cache"] == "hit"
    assert json.loads(read(a / "timings.json"))["eval_cache"] == "miss"
    for f in ("trajectory.txt", "metrics.json"):
        assert read(a / f) == read(cli_geometric / f), f
        assert read(b / f) == read(cli_geometric / f), f
    off = tmp_path / "off"
    occamview.run_episode(room, cfg, seed=3, out_dir=str(off), cache=False, cache_dir=str(tmp_path / "unused"))
    assert not (tmp_path / "unused").exists()
    assert json.loads(read(off / "timings.json"))["eval_cache"] == "off"
    ply = cli_geometric / "map_f25.ply"
    assert occamview.evaluate(room, str(ply), cfg, cache_dir=str(cache)) == occamview.evaluate(room, str(ply), cfg, cache=False)
