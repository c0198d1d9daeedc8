#pragma once
// A detector in another process (for example a GroundingDINO service), spoken to in JSON lines
// over its stdin/stdout. Request, one line per detection update:
//   {"frame": 12, "image": "/run/detector/frame_000012.png", "width": 300, "height": 170,
//    "queries": ["chair", "bed"]}
// Reply, one line:
//   {"detections": [{"box": [x0, y0, x1, y1], "label": "chair", "score": 0.81}, ...]}
// Boxes in pixels of the PNG. A reply slower than the timeout, a crash (EOF) or a malformed line
// is logged and counts as no detections for that update; the process is restarted at the next one.

#include <string>
#include <vector>

#include "occamview/objects/detector.h"

namespace occamview {

struct ExternalDetectorConfig {
  std::string command;          ///< run with /bin/sh -c
  double timeout_s = 10.0;
  std::string image_dir;        ///< where the frames are written as PNG (created)
  std::vector<std::string> queries;
  double score_threshold = 0.0; ///< η_det applied to the replies
};

class ExternalDetector : public Detector {
 public:
  explicit ExternalDetector(ExternalDetectorConfig config);
  ~ExternalDetector() override;
  ExternalDetector(const ExternalDetector&) = delete;
  ExternalDetector& operator=(const ExternalDetector&) = delete;
  std::vector<Detection> detect(const Frame& frame, int frame_index) override;
  std::string name() const override { return "external"; }
  std::vector<std::string> takeErrors() override;

 private:
  void start();
  void stop();
  ExternalDetectorConfig config_;
  int pid_ = -1, to_child_ = -1, from_child_ = -1;
  std::string buffer_;
  std::vector<std::string> errors_;
};

}  // namespace occamview
