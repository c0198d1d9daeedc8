#pragma once
// The detectors, by the name `detector.type` gives them. A detector is one file under
// src/objects/ that defines its factory, plus one OCCAMVIEW_REGISTER line in detector_registry.cpp.

#include <cstdint>
#include <string>
#include <vector>

#include "occamview/core/registry.h"
#include "occamview/objects/detector.h"
#include "occamview/objects/segments_detector.h"

namespace occamview {

/// What a detector may be built from (the detector.* settings and what the episode knows).
struct DetectorSetup {
  /// Per scene instance id: its class and whether it is never detected (structural, or not in the
  /// vocabulary Q when one is given). What the oracle reads; real detectors ignore it.
  std::vector<std::string> classes;
  std::vector<std::uint8_t> structural;
  std::vector<std::string> queries;  ///< the vocabulary Q (empty: every non-structural class the detector knows)
  double score_threshold = 0.25;     ///< η_det
  std::string noise = "none";        ///< oracle: none | realistic | custom (the oracle fields below)
  OracleDetectorConfig oracle;       ///< oracle: area rule and the custom noise fields
  std::string model_path;            ///< ONNX detectors: the model file
  std::string command;               ///< external: the command (/bin/sh -c)
  double timeout_s = 10.0;           ///< external: reply deadline
  std::string image_dir;             ///< external: where frames are written (empty: a temporary directory)
  std::uint64_t seed = 0;            ///< the episode seed (the oracle's noise stream)
  SegmentsConfig segments;           ///< segments: its parameters
  std::vector<std::string> parts;    ///< union: the detectors whose boxes it returns together
};

using DetectorRegistry = Registry<Detector, DetectorSetup>;

/// Every built-in detector: oracle, yolox, yolov8, external, segments, union.
/// One registry in the process (a function-local static of libOccamView, built with the built-ins on
/// first use, so no static-initialisation order matters); a program adds its own with OCCAMVIEW_REGISTER.
DetectorRegistry& detectorRegistry();

}  // namespace occamview
