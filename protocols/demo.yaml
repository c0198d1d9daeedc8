# The demo (scripts/demo): one room where OccamView acts under the rooms protocol's settings, seed 0,
# every budget, geometric against OccamView with the oracle detector at its realistic noise.
# The room is the one of the rooms set where OccamView changed the most geometric choices at seed 0
# (4 of 14 planning steps in the rooms rerun; chosen by that count, not by its ΔC.R.). It is an
# evaluation scene: the demo illustrates the method, it is not evidence for it.
name: demo
scenes:
  - {name: 2br_bedroom1, home: 2BedroomApartment, room: "Bedroom #1"}
budgets: [40, 80, 120, 160, 200]
seeds: [0]
config:
  grid: {surface_dist_m: 0.5}
methods:
  - name: geometric
    config: {method: geometric}
  - name: occamview
    # prune: false scores every candidate's AC exactly (the same choices; the demo prints the ACs)
    config: {method: occamview, detector: {type: oracle, noise: realistic}, occamview: {prune: false}}
