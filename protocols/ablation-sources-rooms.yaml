# Object sources at f80 and f160 on the rooms set of ablation-detector-rooms: the geometric
# baseline, the oracle (realistic noise) for the gain to recover, YOLOv8n alone, and the sources
# that need no trained model or confirm across views (docs/detectors.md, "Objects without a
# model"). Confirmation: 2 views, scores down to 0.1, association by place.
name: ablation-sources-rooms
kind: ablation
baseline: geometric
scenes:
  - {name: round_living, home: 1BedroomApartmentWithRoundWall, room: "Living room"}
  - {name: 2br_bedroom1, home: 2BedroomApartment, room: "Bedroom #1"}
  - {name: bow_living, home: 2BedroomApartmentWithBowWindow, room: "Living room"}
  - {name: 3br_kitchen, home: 3BedroomApartment, room: "Kitchen"}
  - {name: basement_living, home: 2BedroomHouseWithBasement, room: "Living room"}
  - {name: attic_bedroom1, home: 3BedroomHouseWithAttic, room: "Bedroom #1"}
  - {name: mezzanine_office, home: 3BedroomHouseWithMezzanine, room: "Office"}
  - {name: 4br_kitchen, home: 4BedroomHouse, room: "Kitchen"}
budgets: [80, 160]
seeds: [0, 500, 1000, 1500, 1999]
config:
  grid: {surface_dist_m: 0.5}
methods:
  - name: geometric
    config: {method: geometric}
  - name: oracle-realistic
    config: {method: occamview, detector: {type: oracle, noise: realistic}}
  - name: yolov8
    config: {method: occamview, detector: {type: yolov8, model: ../shared/models/yolov8n_coco_fp32_cv46.onnx, score_threshold: 0.35}}
  - name: yolov8-confirm
    config: {method: occamview, detector: {type: yolov8, model: ../shared/models/yolov8n_coco_fp32_cv46.onnx, score_threshold: 0.35},
             memory: {confirm_views: 2, confirm_floor: 0.1, associate: any}}
  - name: segments
    config: {method: occamview, detector: {type: segments}}
  - name: segments-confirm
    config: {method: occamview, detector: {type: segments}, memory: {confirm_views: 2, confirm_floor: 0.1, associate: any}}
  - name: union
    config: {method: occamview, detector: {type: union, union: [yolov8, segments], model: ../shared/models/yolov8n_coco_fp32_cv46.onnx, score_threshold: 0.35},
             memory: {associate: any}}
