"""What a Python selector costs: the C++ geometric selector against a Python one that returns the
same choice, on the same episode (same frames, same map), timed in one process.

    scripts/python bench/python_selector_overhead.py [--scene DIR] [--budgets 40,80] [--repeats 2]

Prints the wall time of each and the ratio; the trajectories must be equal (checked).
"""

import argparse
import time

import numpy as np

import occamview


class PyGeometric(occamview.ViewSelector):
    name = "geometric"

    def __init__(self):
        self.calls = 0
        self.seconds = 0.0

    def select(self, context, candidates):
        t0 = time.perf_counter()
        self.calls += 1
        i = int(np.argmax(candidates["ig_geo"]))
        self.seconds += time.perf_counter() - t0
        return i


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--scene")
    ap.add_argument("--budgets", default="40,80")
    ap.add_argument("--repeats", type=int, default=2)
    args = ap.parse_args()
    scene = occamview.Scene.load(args.scene) if args.scene else occamview.Scene.import_sh3d("Studio", room="Bedroom")
    cfg = occamview.Config({"budgets": [int(b) for b in args.budgets.split(",")], "grid": {"surface_dist_m": 0.5}})
    cpp, py = [], []
    for _ in range(args.repeats):
        t0 = time.perf_counter()
        a = occamview.run_episode(scene, cfg, seed=0, selector="geometric")
        cpp.append(time.perf_counter() - t0)
        sel = PyGeometric()
        t0 = time.perf_counter()
        b = occamview.run_episode(scene, cfg, seed=0, selector=sel)
        py.append(time.perf_counter() - t0)
        assert a == b, "the Python selector changed the episode"
    c, p = min(cpp), min(py)
    print(f"C++ geometric {c:.2f} s, Python geometric {p:.2f} s (best of {args.repeats}): "
          f"ratio {p / c:.4f}, {sel.calls} select() calls, {1e3 * sel.seconds / max(sel.calls, 1):.3f} ms "
          f"each inside Python")


if __name__ == "__main__":
    main()
