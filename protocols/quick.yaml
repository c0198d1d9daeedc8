# CI-sized: 2 rooms, f40/f80, one seed, the two methods and the three baseline selectors
# (runs in scripts/test).
name: quick
scenes:
  - {name: studio_bedroom, home: Studio, room: Bedroom}
  - {name: studio_kitchen, home: Studio, room: Kitchen}
budgets: [40, 80]
seeds: [0]
config:
  grid: {surface_dist_m: 0.5}
  eval: {gt_density_per_m2: 500}  # half the default: CI-sized
methods:
  - name: geometric
    config: {method: geometric}
  - name: occamview
    config: {method: occamview, detector: {noise: realistic}}
  - name: random
    config: {method: random}
  - name: nearest
    config: {method: nearest}
  - name: ac-only
    config: {method: ac-only, detector: {noise: realistic}}
