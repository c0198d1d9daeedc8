#include "occamview/objects/detector.h"

#include <algorithm>
#include <cmath>

#include "occamview/core/error.h"

namespace occamview {

OracleDetector::OracleDetector(std::vector<std::string> classes, std::vector<std::uint8_t> structural,
                               OracleDetectorConfig config)
    : classes_(std::move(classes)), structural_(std::move(structural)), config_(config) {
  if (classes_.size() != structural_.size()) throw ConfigError("OracleDetector: classes and structural differ in length");
  if (!(config_.area_scale_px > 0)) throw ConfigError("detector.area_scale_px: must be > 0");
}

std::vector<Detection> OracleDetector::detect(const Frame& f) {
  const int w = f.instance.width(), h = f.instance.height();
  struct Box {
    int x0 = 1 << 30, y0 = 1 << 30, x1 = -1, y1 = -1;
    long area = 0;
  };
  std::vector<Box> boxes(classes_.size());
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      const int id = f.instance.at(x, y);
      if (id < 0 || static_cast<std::size_t>(id) >= boxes.size() || structural_[static_cast<std::size_t>(id)]) continue;
      Box& b = boxes[static_cast<std::size_t>(id)];
      b.x0 = std::min(b.x0, x);
      b.y0 = std::min(b.y0, y);
      b.x1 = std::max(b.x1, x);
      b.y1 = std::max(b.y1, y);
      ++b.area;
    }
  }
  std::vector<Detection> out;
  for (std::size_t id = 0; id < boxes.size(); ++id) {  // instance order: deterministic
    const Box& b = boxes[id];
    if (b.area < config_.min_area_px) continue;
    const int sides = (b.x0 == 0) + (b.y0 == 0) + (b.x1 == w - 1) + (b.y1 == h - 1);
    const double score = (1.0 - std::exp(-static_cast<double>(b.area) / config_.area_scale_px)) *
                         (1.0 - config_.truncation_penalty * sides / 4.0);
    if (score < config_.score_threshold) continue;
    out.push_back({static_cast<float>(b.x0), static_cast<float>(b.y0), static_cast<float>(b.x1 + 1),
                   static_cast<float>(b.y1 + 1), classes_[id], static_cast<float>(score)});
  }
  return out;
}

}  // namespace occamview
