# MP3D-like: the five whole single-storey apartments, surface_dist 0.3 m as ActiveGAMER uses for large scenes.
name: homes
scenes:
  - {name: studio, home: Studio}
  - {name: round, home: 1BedroomApartmentWithRoundWall}
  - {name: 2br, home: 2BedroomApartment}
  - {name: bow, home: 2BedroomApartmentWithBowWindow}
  - {name: 3br, home: 3BedroomApartment}
budgets: [40, 80, 120, 160, 200]
seeds: [0, 500, 1000, 1500, 1999]
config:
  grid: {surface_dist_m: 0.3}
methods:
  - name: geometric
    config: {method: geometric}
  - name: occamview
    # the oracle with the realistic noise preset stands in for an open-vocabulary detector
    config: {method: occamview, detector: {type: oracle, noise: realistic}}
  - name: occamview-yolox
    config: {method: occamview, detector: {type: yolox, model: ../shared/models/yolox_nano.onnx, score_threshold: 0.3}}
