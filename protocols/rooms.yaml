# Replica-like: 8 single rooms cut from different Sweet Home 3D homes (doors closed), all budgets, the paper's seeds.
name: rooms
scenes:
  - {name: round_living, home: 1BedroomApartmentWithRoundWall, room: "Living room"}
  - {name: 2br_bedroom1, home: 2BedroomApartment, room: "Bedroom #1"}
  - {name: bow_living, home: 2BedroomApartmentWithBowWindow, room: "Living room"}
  - {name: 3br_kitchen, home: 3BedroomApartment, room: "Kitchen"}
  - {name: basement_living, home: 2BedroomHouseWithBasement, room: "Living room"}
  - {name: attic_bedroom1, home: 3BedroomHouseWithAttic, room: "Bedroom #1"}
  - {name: mezzanine_office, home: 3BedroomHouseWithMezzanine, room: "Office"}
  - {name: 4br_kitchen, home: 4BedroomHouse, room: "Kitchen"}
budgets: [40, 80, 120, 160, 200]
seeds: [0, 500, 1000, 1500, 1999]
config:
  grid: {surface_dist_m: 0.5}
methods:
  - name: geometric
    config: {method: geometric}
  - name: occamview
    # the oracle with the realistic noise preset stands in for an open-vocabulary detector
    config: {method: occamview, detector: {type: oracle, noise: realistic}}
  - name: occamview-yolox
    config: {method: occamview, detector: {type: yolox, model: ../shared/models/yolox_nano.onnx, score_threshold: 0.3}}
