# Detectors at f160 on the homes set: a perfect detector with every class and with COCO's
# vocabulary only, and the two real COCO detectors on anti-aliased frames at the sensor size and
# at the paper's 1200x680 (η_det per model from occamview detect --score, docs/detectors.md).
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
  - name: oracle-realistic
    config: {method: occamview, detector: {type: oracle, noise: realistic}}
  - name: oracle-realistic-coco
    config: {method: occamview, detector: {type: oracle, noise: realistic, vocabulary: coco}}
  - name: yolox
    config: {method: occamview, detector: {type: yolox, model: ../shared/models/yolox_nano.onnx, score_threshold: 0.3}}
  - name: yolox-1200
    config: {method: occamview, detector: {type: yolox, model: ../shared/models/yolox_nano.onnx, score_threshold: 0.3, resolution: 1200x680}}
  - name: yolov8
    config: {method: occamview, detector: {type: yolov8, model: ../shared/models/yolov8n_coco_fp32_cv46.onnx, score_threshold: 0.35}}
  - name: yolov8-1200
    config: {method: occamview, detector: {type: yolov8, model: ../shared/models/yolov8n_coco_fp32_cv46.onnx, score_threshold: 0.35, resolution: 1200x680}}
