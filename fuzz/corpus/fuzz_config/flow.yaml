{grid: {surface_dist_m: 0.5, shell: resolve}, eval: {gt_points: 100000}, seed: 7}
