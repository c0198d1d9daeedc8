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
  std::int32_t instance = -1;  ///< the scene instance behind it (oracle only; −1 unknown or false positive)
  /// Optional instance mask, mask_width × mask_height row-major (1 = the object's pixel), in the
  /// pixels of the frame the detector saw; empty: the box only. With a mask the object memory lifts
  /// exactly the mask's valid depth pixels (no depth band).
  std::vector<std::uint8_t> mask;
  int mask_width = 0, mask_height = 0;
};

class Detector {
 public:
  virtual ~Detector() = default;
  /// Detections on one frame with score ≥ the detector's threshold (η_det).
  virtual std::vector<Detection> detect(const Frame& frame, int frame_index) = 0;
  virtual std::string name() const = 0;
  /// Problems since the last call (timeouts, crashes, malformed replies), for the planning log.
  virtual std::vector<std::string> takeErrors() { return {}; }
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
  /// η_det (eq. 3), for every detector type: 0.25 drops the oracle's boxes under ≈ 300 visible
  /// pixels and YOLOX's low-confidence tail (its demo uses 0.25–0.35).
  double score_threshold = 0.25;
  // Noise model (off by default; `realistic` preset below). Draws come from a stream seeded by the
  // episode seed and the frame index, in a fixed order: same seed, same detections.
  double miss_probability = 0.0;  ///< a true detection is dropped with this probability
  double box_jitter = 0.0;        ///< each box edge moves by N(0, jitter · box size)
  double score_noise = 0.0;       ///< score += N(0, this), clamped to [0, 1]
  double label_confusion = 0.0;   ///< the label becomes another object class with this probability
  double false_positives = 0.0;   ///< mean number of spurious boxes per frame (Poisson)
  std::uint64_t seed = 0;
  /// The documented `realistic` preset, standing in for an open-vocabulary detector: misses 15 %,
  /// jitters box edges by 10 % of the box size, score noise σ 0.1, confuses 5 % of labels, adds
  /// 0.3 false positives per frame (random box, random object label, score U(0.2, 0.6)).
  static OracleDetectorConfig realistic();
};

/// Boxes from the instance image: one per visible non-structural instance (the box of its
/// pixels, which like a real detector's box also holds background), label = its class.
class OracleDetector : public Detector {
 public:
  /// `classes[id]` and `structural[id]` describe instance id.
  OracleDetector(std::vector<std::string> classes, std::vector<std::uint8_t> structural, OracleDetectorConfig config = {});
  std::vector<Detection> detect(const Frame& frame, int frame_index) override;
  std::string name() const override { return "oracle"; }

 private:
  /// The noise of config_ (misses, jitter, score noise, label confusion, false positives) on the
  /// exact boxes, from the seeded stream of this frame.
  std::vector<Detection> addNoise(std::vector<Detection> exact, int width, int height, int frame_index) const;

  std::vector<std::string> classes_;
  std::vector<std::uint8_t> structural_;
  std::vector<std::string> object_classes_;  // distinct non-structural classes, first-seen order (label confusion)
  OracleDetectorConfig config_;
};

}  // namespace occamview
