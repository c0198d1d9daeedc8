# Object sources at f80 and f160 on the homes set of ablation-detector-homes (whole apartments):
# the geometric baseline, the oracle (realistic noise) for the gain to recover, YOLOv8n alone, and
# the sources that need no trained model or confirm across views (docs/detectors.md, "Objects
# without a model"). Confirmation: 2 views, scores down to 0.1, association by place.
name: ablation-sources-homes
kind: ablation
baseline: geometric
scenes:
  - {name: studio, home: Studio}
  - {name: round, home: 1BedroomApartmentWithRoundWall}
  - {name: 2br, home: 2BedroomApartment}
  - {name: bow, home: 2BedroomApartmentWithBowWindow}
  - {name: 3br, home: 3BedroomApartment}
budgets: [80, 160]
seeds: [0, 500, 1000, 1500, 1999]
config:
  grid: {surface_dist_m: 0.3}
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
