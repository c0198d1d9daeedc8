"""Step-wise control: the agent stops at every planning step and Python chooses where it goes.

    scripts/python examples/python/step_loop.py [--scene DIR] [--budgets 40,80] [--policy geometric|far]

The loop looks at the candidates, the occupancy grid and the latest frame, and picks a target:
"geometric" takes the backbone's choice (the same episode as `occamview run --method geometric`),
"far" the most informative candidate at least 1.5 m away.
"""

import argparse

import numpy as np

import occamview


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--scene", help="a native scene directory (default: Studio's bedroom)")
    ap.add_argument("--budgets", default="40,80")
    ap.add_argument("--policy", choices=["geometric", "far"], default="far")
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args()
    scene = occamview.Scene.load(args.scene) if args.scene else occamview.Scene.import_sh3d("Studio", room="Bedroom")
    config = occamview.Config({"budgets": [int(b) for b in args.budgets.split(",")], "grid": {"surface_dist_m": 0.5}})

    with occamview.Env(scene, config, seed=args.seed) as env:
        obs = env.reset()
        while not env.done:
            cands = env.candidates()
            here = obs["T_W_C"][:3, 3]
            dist = np.linalg.norm(cands["T_W_C"][:, :3, 3] - here, axis=1)
            if args.policy == "far" and np.any(dist >= 1.5):
                choice = int(np.argmax(np.where(dist >= 1.5, cands["ig_geo"], -np.inf)))
            else:
                choice = int(cands["suggested"])
            unknown = float(np.mean(env.grid()["states"] == 0))
            print(f"frame {obs['frame']:3d}: {len(dist):3d} candidates, grid {100 * unknown:.1f} % unknown; "
                  f"target {dist[choice]:.2f} m away (IG_geo {cands['ig_geo'][choice]:.3f})", end="")
            obs, info = env.step(choice)
            print(": unreachable, choosing again" if info["same_step"] else f"; {info['budget_left']} frames left")
            for b in info["metrics"]:
                o = b["observable"]
                print(f"  f{b['budget']}: C.R. obs {o['completion_ratio_pct']:.2f} %, Comp. obs "
                      f"{o['completion_cm']:.2f} cm, {env.map()['means'].shape[0]} Gaussians")


if __name__ == "__main__":
    main()
