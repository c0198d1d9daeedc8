# The Studio apartment, seed 0, every budget, geometric against OccamView with the exact oracle
# detector (the demo of earlier versions; docs/performance.md's episode).
name: demo-studio
scenes:
  - {name: studio, home: Studio}
budgets: [40, 80, 120, 160, 200]
seeds: [0]
config:
  grid: {surface_dist_m: 0.5}
methods:
  - name: geometric
    config: {method: geometric}
  - name: occamview
    config: {method: occamview}
