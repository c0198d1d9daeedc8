#pragma once
// 2D object detectors behind one interface (paper eq. 3). OracleDetector reads the simulator's
// instance image; OnnxDetector (YOLOX) and ExternalDetector (JSON lines) are later additions.

#include <cstdint>
#include <string>
#include <vector>

#include "occamview/core/frame.h"

namespace occamview {

struct Detection {
  float x0 = 0, y0 = 0, x1 = 0, y1 = 0;  ///< box in pixels, [x0, x1) × [y0, y1)
  std::string label;
  float score = 0;
};

class Detector {
 public:
  virtual ~Detector() = default;
  /// Detections on one frame with score ≥ the detector's threshold (η_det).
  virtual std::vector<Detection> detect(const Frame& frame) = 0;
  virtual std::string name() const = 0;
};

struct OracleDetectorConfig {
  /// An instance needs at least this many visible pixels to be detected (a real detector misses
  /// tiny objects too): 0.2 % of a 300×170 image.
  int min_area_px = 100;
  /// Score = (1 − exp(−area / area_scale)) · (1 − truncation_penalty · t), t = share of the box's
  /// four sides on the image border. area_scale = 2 % of the 300×170 image: an object filling
  /// 2 % of the view scores 0.63, 6 % scores 0.95.
  double area_scale_px = 1020;
  double truncation_penalty = 0.5;
  double score_threshold = 0.0;  ///< η_det
};

/// Boxes from the instance image: one per visible non-structural instance (the box of its
/// pixels, which like a real detector's box also holds background), label = its class.
class OracleDetector : public Detector {
 public:
  /// `classes[id]` and `structural[id]` describe instance id.
  OracleDetector(std::vector<std::string> classes, std::vector<std::uint8_t> structural,
                 OracleDetectorConfig config = {});
  std::vector<Detection> detect(const Frame& frame) override;
  std::string name() const override { return "oracle"; }

 private:
  std::vector<std::string> classes_;
  std::vector<std::uint8_t> structural_;
  OracleDetectorConfig config_;
};

}  // namespace occamview
