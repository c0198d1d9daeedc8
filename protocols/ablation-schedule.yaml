# The detection schedule of eq. 3 on the development rooms (in no evaluation protocol): K and where
# the detector runs. The default (paper-k10) detects on frame 0 and then every K frames, on paths
# too; earlier-rule is the schedule before that (planning steps only, once K frames arrived).
# Criterion, as for λ: observable C.R. averaged over the five budgets, both rooms, both seeds.
name: ablation-schedule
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
  - name: paper-k10
    config: {method: occamview, detector: {noise: realistic}}
  - name: k5
    config: {method: occamview, detector: {noise: realistic}, detection_every: 5}
  - name: k20
    config: {method: occamview, detector: {noise: realistic}, detection_every: 20}
  - name: no-first-frame
    config: {method: occamview, detector: {noise: realistic}, detect_first_frame: false}
  - name: no-path
    config: {method: occamview, detector: {noise: realistic}, detect_along_path: false}
  - name: earlier-rule
    config: {method: occamview, detector: {noise: realistic}, detect_first_frame: false, detect_along_path: false}
