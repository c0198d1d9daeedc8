#include "occamview/objects/detector_registry.h"

namespace occamview {

// One OCCAMVIEW_REGISTER line a strategy (core/registry.h); the factory lives in its own file.
DetectorRegistry& detectorRegistry() {
  static DetectorRegistry registry = [] {
    DetectorRegistry r("detector.type", "");
    OCCAMVIEW_REGISTER(r, "oracle", makeOracleDetector, "boxes from the simulator's instance image, optional noise")
    OCCAMVIEW_REGISTER_CHECKED(r, "yolox", makeYoloxDetector, checkYoloxSetup, "YOLOX-Nano through OpenCV DNN, COCO classes")
    OCCAMVIEW_REGISTER_CHECKED(r, "yolov8", makeYolov8Detector, checkYolov8Setup,
                               "YOLOv8n through OpenCV DNN, COCO classes (AGPL-3.0 weights)")
    OCCAMVIEW_REGISTER_CHECKED(r, "external", makeExternalDetector, checkExternalSetup,
                               "JSON lines over a subprocess, detector.command")
    OCCAMVIEW_REGISTER_CHECKED(r, "segments", makeSegmentsDetector, checkSegmentsSetup,
                               "class-agnostic boxes of what is left of the depth frame without its floor, ceiling and walls")
    OCCAMVIEW_REGISTER_CHECKED(r, "union", makeUnionDetector, checkUnionSetup,
                               "the boxes of every detector of detector.union together (e.g. [yolov8, segments])")
    return r;
  }();
  return registry;
}

}  // namespace occamview
