#pragma once
// YOLOX-Nano through OpenCV DNN (../shared/models/README.md): letterboxed BGR 416×416 input in
// 0..255, the raw head decoded over strides 8/16/32, score = objectness × class probability,
// class-wise NMS. COCO-80 names; the vocabulary Q is a list of query words mapped to them.

#include <memory>
#include <string>
#include <vector>

#include "occamview/objects/detector.h"

namespace occamview {

/// The 80 COCO class names in the model's output order.
const std::vector<std::string>& cocoClassNames();
/// COCO classes of a query word: the COCO name itself, or a synonym ("sofa" → "couch",
/// "table" → "dining table", "plant" → "potted plant", "television" → "tv", …). Empty when none.
std::vector<std::string> cocoClassesForQuery(const std::string& query);
/// The default vocabulary: the indoor object and furniture classes of COCO (no people, animals,
/// vehicles or outdoor things; COCO has no structural class).
const std::vector<std::string>& defaultIndoorQueries();

struct OnnxDetectorConfig {
  std::string model_path;
  double score_threshold = 0.3;  ///< η_det: YOLOX's own demo threshold range (0.25–0.35); the README's chairs score 0.87
  double nms_iou = 0.45;
  int input_size = 416;
  std::vector<std::string> queries;  ///< Q; empty = defaultIndoorQueries()
};

class OnnxDetector : public Detector {
 public:
  /// Loads the model. A missing file or one OpenCV cannot read is a clear error here, at start-up.
  explicit OnnxDetector(OnnxDetectorConfig config);
  ~OnnxDetector() override;
  std::vector<Detection> detect(const Frame& frame, int frame_index) override;
  std::string name() const override { return "yolox"; }
  /// Available in this build (OpenCV DNN found at configure time).
  static bool available();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  OnnxDetectorConfig config_;
  std::vector<std::uint8_t> wanted_;  // per COCO class: in Q
};

}  // namespace occamview
