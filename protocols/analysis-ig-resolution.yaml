# Does the IG render's resolution (43x75) quantise IG and narrow the geo-floor? The development rooms'
# OccamView episodes, logging at every planning step the floor that IG at 85x150 and 170x300 would
# give for the same pool and map (planning.jsonl ig_resolution; behaviour unchanged).
name: analysis-ig-resolution
scenes:
  - {name: bow_dining, home: 2BedroomApartmentWithBowWindow, room: "Dining room"}
  - {name: 2br_kitchen, home: 2BedroomApartment, room: Kitchen}
budgets: [40, 80, 120, 160, 200]
seeds: [0, 500]
config:
  grid: {surface_dist_m: 0.5}
  info_gain: {compare_downscales: [2, 1]}
methods:
  - name: occamview
    config: {method: occamview, detector: {noise: realistic}}
