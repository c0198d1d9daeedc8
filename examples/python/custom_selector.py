"""A view selector in 20 lines of numpy, run inside the C++ episode against the geometric one.

    scripts/python examples/python/custom_selector.py [--scene DIR] [--budgets 40,80] [--lam 0.05]

Without --scene it imports Sweet Home 3D's Studio bedroom. Prints both metrics tables.
"""

import argparse

import numpy as np

import occamview


class NearAndInformative(occamview.ViewSelector):
    """argmax IG_geo - lam * distance: the geometric gain, minus a price per metre travelled."""

    name = "near-informative"

    def __init__(self, lam):
        self.lam = lam

    def select(self, context, candidates):
        here = context["T_W_C"][:3, 3]
        dist = np.linalg.norm(candidates["T_W_C"][:, :3, 3] - here, axis=1)
        score = candidates["ig_geo"] - self.lam * dist
        best = int(np.argmax(score))  # ties: the lowest index, as the built-in selectors
        return best, {"score": float(score[best]), "distance_m": float(dist[best])}


def table(metrics):
    print(f"\n{metrics['scene']}, {metrics['method']}, seed {metrics['seed']}")
    print("| budget | C.R. obs (%) | Comp. obs (cm) | Acc. obs (cm) | path (m) |")
    print("|---:|---:|---:|---:|---:|")
    for b in metrics["budgets"]:
        o = b["observable"]
        print(f"| f{b['budget']} | {o['completion_ratio_pct']:.2f} | {o['completion_cm']:.2f} | "
              f"{o['accuracy_cm']:.2f} | {b['travelled_m']:.2f} |")


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--scene", help="a native scene directory (default: Studio's bedroom)")
    ap.add_argument("--budgets", default="40,80")
    ap.add_argument("--lam", type=float, default=0.05, help="price of a metre, in IG_geo units")
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args()
    scene = occamview.Scene.load(args.scene) if args.scene else occamview.Scene.import_sh3d("Studio", room="Bedroom")
    config = occamview.Config({"budgets": [int(b) for b in args.budgets.split(",")], "grid": {"surface_dist_m": 0.5}})
    table(occamview.run_episode(scene, config, seed=args.seed, selector="geometric"))
    table(occamview.run_episode(scene, config, seed=args.seed, selector=NearAndInformative(args.lam)))


if __name__ == "__main__":
    main()
