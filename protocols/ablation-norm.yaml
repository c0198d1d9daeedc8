# Normalisation of IG_geo and AC over the candidate set (eq. 10–11) at the frozen λ, on the
# development rooms: division by the maximum (default) against min–max ("normalized to [0,1] over
# the current candidate set"). Same criterion as the λ sweep.
name: ablation-norm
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
  - name: max
    config: {method: occamview, detector: {noise: realistic}, occamview: {normalisation: max}}
  - name: minmax
    config: {method: occamview, detector: {noise: realistic}, occamview: {normalisation: minmax}}
