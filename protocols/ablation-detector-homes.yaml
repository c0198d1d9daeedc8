# Detectors at f160 on the homes set.
name: ablation-detector-homes
scenes:
  - {name: studio, home: Studio}
  - {name: round, home: 1BedroomApartmentWithRoundWall}
  - {name: 2br, home: 2BedroomApartment}
  - {name: bow, home: 2BedroomApartmentWithBowWindow}
  - {name: 3br, home: 3BedroomApartment}
budgets: [160]
seeds: [0, 500, 1000, 1500, 1999]
config:
  grid: {surface_dist_m: 0.3}
methods:
  - name: geometric
    config: {method: geometric}
  - name: oracle-exact
    config: {method: occamview, detector: {type: oracle, noise: none}}
  - name: oracle-realistic
    config: {method: occamview, detector: {type: oracle, noise: realistic}}
  - name: yolox
    config: {method: occamview, detector: {type: yolox, model: ../shared/models/yolox_nano.onnx}}
