#pragma once
// A detector in another process (for example a GroundingDINO service), spoken to in JSON lines
// over its stdin/stdout (protocol 2; docs/detectors.md, "External detectors"). Request, one line
// per detection update:
//   {"protocol": 2, "frame": 12, "image": "/run/detector/frame_000012.png", "width": 300,
//    "height": 170, "queries": ["chair", "bed"],
//    "depth": "/run/detector/frame_000012_depth.png", "depth_scale": 1000,
//    "intrinsics": {"fx": 150, "fy": 150, "cx": 149.5, "cy": 84.5},
//    "T_W_C": [[r00, r01, r02, tx], [r10, r11, r12, ty], [r20, r21, r22, tz], [0, 0, 0, 1]]}
// (the depth PNG is 16-bit, metres = value / depth_scale, 0 = no depth). Reply, one line:
//   {"frame": 12, "detections": [{"box": [x0, y0, x1, y1], "label": "chair", "score": 0.81}, ...]}
// A detection may carry a mask instead of or beside its box: "mask": {"png": PATH, "id": k} (the
// pixels equal to k in an 8- or 16-bit PNG of the frame's size) or "mask": {"rle": [n0, n1, ...]}
// (row-major run lengths over the frame, alternating outside / inside, starting outside); a
// detection with a mask and no box gets the mask's bounds. Protocol 1 clients (box only, ignoring
// the fields they do not know) keep working.
// "frame" repeats the request's; a reply naming another frame is stale and skipped, and lines that
// arrive between updates are dropped (both logged). A reply without "frame" (the first version of
// this protocol) is taken as the answer to the pending request.
// Boxes in pixels of the PNG. A reply slower than the timeout, a crash (EOF) or a malformed line
// is logged and counts as no detections for that update; the process is restarted at the next one.
// The command runs in its own process group; stopping it (after a failure, and at the end) closes
// its stdin, waits kStopGraceS, sends SIGTERM to the whole group, waits kStopTermS, then SIGKILL:
// nothing it started outlives the run.

#include <string>
#include <vector>

#include "occamview/objects/detector.h"

namespace occamview {

struct ExternalDetectorConfig {
  std::string command;  ///< run with /bin/sh -c
  double timeout_s = 10.0;
  /// Where the frames are written as PNG, created at the first detection (never before: a run
  /// checks its output directory after building its detector). Empty: a private temporary
  /// directory of this detector's own, removed with it.
  std::string image_dir;
  std::vector<std::string> queries;
  double score_threshold = 0.0;  ///< η_det applied to the replies
};

/// The detections of one reply line: boxes with finite pixel coordinates and x1 > x0, y1 > y0,
/// a label and a score; detections scoring below `score_threshold` are left out, those whose
/// score is not in [0, 1] too (described in *dropped). FormatError on a malformed line.
/// `width` × `height` is the frame's size (masks must cover it; 0: masks are refused).
std::vector<Detection> parseDetectorReply(const std::string& line, double score_threshold,
                                          std::vector<std::string>* dropped = nullptr, int width = 0, int height = 0);

class ExternalDetector : public Detector {
 public:
  static constexpr double kStopGraceS = 0.5;  ///< after closing stdin, before SIGTERM
  static constexpr double kStopTermS = 1.0;   ///< after SIGTERM, before SIGKILL
  explicit ExternalDetector(ExternalDetectorConfig config);
  ~ExternalDetector() override;
  ExternalDetector(const ExternalDetector&) = delete;
  ExternalDetector& operator=(const ExternalDetector&) = delete;
  std::vector<Detection> detect(const Frame& frame, int frame_index) override;
  std::string name() const override { return "external"; }
  std::vector<std::string> takeErrors() override;
  /// The detector's process group (= its pid), -1 when it is not running (for tests).
  int processGroup() const { return pid_; }

 private:
  void start();
  void stop();
  void warn(int frame_index, const std::string& what);  ///< logged and kept for takeErrors()
  const std::string& imageDir();                        ///< config_.image_dir, created on first use
  ExternalDetectorConfig config_;
  std::string temp_dir_;  ///< the private temporary directory when config_.image_dir was empty
  int pid_ = -1, to_child_ = -1, from_child_ = -1;
  std::string buffer_;
  std::vector<std::string> errors_;
};

}  // namespace occamview
