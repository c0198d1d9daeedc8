#include "occamview/objects/detector_registry.h"

namespace occamview {

// One line a detector: its config name, its factory (defined in its own file) and what it is.
#define OCCAMVIEW_DETECTOR(name, factory, doc)                     \
  {                                                                \
    std::unique_ptr<Detector> factory(const DetectorSetup& setup); \
    r.add(name, doc, factory);                                     \
  }

const DetectorRegistry& detectorRegistry() {
  static const DetectorRegistry registry = [] {
    DetectorRegistry r("detector.type", "");
    OCCAMVIEW_DETECTOR("oracle", makeOracleDetector, "boxes from the simulator's instance image, optional noise")
    OCCAMVIEW_DETECTOR("yolox", makeYoloxDetector, "YOLOX-Nano through OpenCV DNN, COCO classes")
    OCCAMVIEW_DETECTOR("external", makeExternalDetector, "JSON lines over a subprocess, detector.command")
    return r;
  }();
  return registry;
}

#undef OCCAMVIEW_DETECTOR

}  // namespace occamview
