#pragma once
// COCO detectors through OpenCV DNN (docs/detectors.md), two model families:
// - YOLOX (YOLOX-Nano): BGR 0..255 letterboxed at the top-left into S×S (416), the raw head
//   [1, rows, 85] decoded over strides 8/16/32, score = objectness × class probability;
// - YOLOv8 (YOLOv8n, anchor-free): RGB / 255 letterboxed centred into S×S (640), outputs `dist`
//   [1, 4, A] (l, t, r, b in grid units) and `scores` [1, 80, A] (sigmoid; score = best class).
// Both: every resize uses area filtering (INTER_AREA), class-wise NMS at nms_iou. COCO-80 names;
// the vocabulary Q is a list of query words mapped to them.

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
/// Whether the ONNX detectors' default vocabulary can name a scene class: it maps to a COCO class
/// of defaultIndoorQueries() (detector.vocabulary coco).
bool cocoNameable(const std::string& class_name);

enum class OnnxFamily { kYolox, kYolov8 };
std::string toString(OnnxFamily family);

struct OnnxDetectorConfig {
  std::string model_path;
  double score_threshold = 0.3;  ///< η_det (the registry passes detector.score_threshold)
  double nms_iou = 0.45;
  int input_size = 0;                ///< S; 0 = the family's (416 YOLOX, 640 YOLOv8)
  std::vector<std::string> queries;  ///< Q; empty = defaultIndoorQueries()
  OnnxFamily family = OnnxFamily::kYolox;
};

/// The `license` entry of an ONNX file's metadata (ModelProto.metadata_props), or "" when the
/// file states none or cannot be read. Reads the top level of the protobuf only.
std::string onnxModelLicence(const std::string& path);

class OnnxDetector : public Detector {
 public:
  /// Loads the model. A missing file or one OpenCV cannot read is a clear error here, at start-up.
  explicit OnnxDetector(OnnxDetectorConfig config);
  ~OnnxDetector() override;
  std::vector<Detection> detect(const Frame& frame, int frame_index) override;
  std::string name() const override { return config_.family == OnnxFamily::kYolox ? "yolox" : "yolov8"; }
  /// A model whose scores are not probabilities (outside [0, 1], or not finite: a graph cut
  /// before its sigmoid, a wrong export) has those detections dropped, each frame said here.
  std::vector<std::string> takeErrors() override;
  /// Available in this build (OpenCV DNN found at configure time).
  static bool available();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  std::vector<Detection> decodeYolox(const Frame& frame);
  std::vector<Detection> decodeYolov8(const Frame& frame);

  /// Counts a score outside [0, 1] (or NaN) at the frame being decoded; false for such a score.
  bool validScore(float score);
  void reportInvalidScores(int frame_index);

  OnnxDetectorConfig config_;
  std::vector<std::uint8_t> wanted_;  // per COCO class: in Q
  std::size_t invalid_scores_ = 0;    // at the frame being decoded
  float worst_score_ = 0;             // the first invalid score of that frame, for the message
  std::vector<std::string> errors_;
};

}  // namespace occamview
