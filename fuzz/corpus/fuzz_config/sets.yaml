method: occamview
budgets: [40, 80]
detector: {noise: realistic, queries: [chair, bed]}
occamview: {lambda: 0.7, normalisation: minmax}
candidates:
  stages:
    - {lattice_m: 1.0, heights_m: [1.2, 1.6], views: 8}
