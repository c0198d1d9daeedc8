// `near-depth`: one box around whatever stands closer than a metre and a half, from the depth
// image alone (no model, no ground truth), scored by the share s of the frame it fills,
// 1 − exp(−s / 0.05) (a twentieth of the frame scores 0.63). A crude proposal source, and what a
// detector of one's own provides: boxes in pixels, a label, a score in [0, 1].

#include <occamview/objects/detector_registry.h>

#include <algorithm>
#include <cmath>
#include <memory>

#include "plugins.h"

namespace example {

namespace {

class NearDepthDetector : public occamview::Detector {
 public:
  explicit NearDepthDetector(double score_threshold) : threshold_(score_threshold) {}
  std::vector<occamview::Detection> detect(const occamview::Frame& frame, int) override {
    const int w = frame.depth.width(), h = frame.depth.height();
    int x0 = w, y0 = h, x1 = -1, y1 = -1;
    long near = 0;
    for (int y = 0; y < h; ++y) {
      for (int x = 0; x < w; ++x) {
        const float z = frame.depth.at(x, y);
        if (!(z > 0.f && z < kNearM)) continue;
        ++near;
        x0 = std::min(x0, x);
        y0 = std::min(y0, y);
        x1 = std::max(x1, x);
        y1 = std::max(y1, y);
      }
    }
    const float share = static_cast<float>(near) / static_cast<float>(std::max(1, w * h));
    const float score = 1.f - std::exp(-share / 0.05f);
    if (near == 0 || score < threshold_) return {};
    occamview::Detection d;
    d.x0 = static_cast<float>(x0);
    d.y0 = static_cast<float>(y0);
    d.x1 = static_cast<float>(x1 + 1);
    d.y1 = static_cast<float>(y1 + 1);
    d.label = "object";
    d.score = score;
    return {d};
  }
  std::string name() const override { return "near-depth"; }

 private:
  static constexpr float kNearM = 1.5f;
  double threshold_;
};

}  // namespace

std::unique_ptr<occamview::Detector> makeNearDepthDetector(const occamview::DetectorSetup& setup) {
  return std::make_unique<NearDepthDetector>(setup.score_threshold);
}

}  // namespace example
