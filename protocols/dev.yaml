# Development rooms for choosing lambda (in no other protocol): geometric and occamview.
name: dev
scenes:
  - {name: bow_dining, home: 2BedroomApartmentWithBowWindow, room: "Dining room"}
  - {name: 2br_kitchen, home: 2BedroomApartment, room: Kitchen}
budgets: [40, 80, 120, 160, 200]
seeds: [0, 500]
config:
  grid: {surface_dist_m: 0.5}
methods:
  - name: geometric
    config: {method: geometric}
  - name: occamview
    config: {method: occamview, detector: {noise: realistic}}
