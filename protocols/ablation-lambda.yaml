# The lambda sweep (eq. 10) on the development rooms; scripts/lambda_sweep runs the same grid.
name: ablation-lambda
scenes:
  - {name: bow_dining, home: 2BedroomApartmentWithBowWindow, room: "Dining room"}
  - {name: 2br_kitchen, home: 2BedroomApartment, room: Kitchen}
budgets: [40, 80, 120, 160, 200]
kind: ablation  # the report: each variant against the baseline (the first method), one table
seeds: [0, 500]
config:
  grid: {surface_dist_m: 0.5}
methods:
  - name: geometric
    config: {method: geometric}
  - name: lambda0.25
    config: {method: occamview, detector: {noise: realistic}, occamview: {lambda: 0.25}}
  - name: lambda0.5
    config: {method: occamview, detector: {noise: realistic}, occamview: {lambda: 0.5}}
  - name: lambda1.0
    config: {method: occamview, detector: {noise: realistic}, occamview: {lambda: 1.0}}
  - name: lambda2.0
    config: {method: occamview, detector: {noise: realistic}, occamview: {lambda: 2.0}}
  - name: lambda4.0
    config: {method: occamview, detector: {noise: realistic}, occamview: {lambda: 4.0}}
