# CI-sized: 2 rooms, f40/f80, one seed, both methods (runs in scripts/test).
name: quick
scenes:
  - {name: studio_bedroom, home: Studio, room: Bedroom}
  - {name: studio_kitchen, home: Studio, room: Kitchen}
budgets: [40, 80]
seeds: [0]
config:
  grid: {surface_dist_m: 0.5}
  eval: {gt_points: 100000}
methods:
  - name: geometric
    config: {method: geometric}
  - name: occamview
    config: {method: occamview, detector: {noise: realistic}}
