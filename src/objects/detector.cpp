#include "occamview/objects/detector.h"

#include <algorithm>
#include <cmath>
#include <random>

#include "occamview/core/angles.h"
#include "occamview/core/error.h"
#include "occamview/core/rng.h"
#include "occamview/objects/detector_registry.h"

namespace occamview {

OracleDetector::OracleDetector(std::vector<std::string> classes, std::vector<std::uint8_t> structural,
                               OracleDetectorConfig config)
    : classes_(std::move(classes)), structural_(std::move(structural)), config_(config) {
  if (classes_.size() != structural_.size()) throw ConfigError("OracleDetector: classes and structural differ in length");
  if (!(config_.area_scale_px > 0)) throw ConfigError("detector.area_scale_px: must be > 0");
  for (std::size_t i = 0; i < classes_.size(); ++i)
    if (!structural_[i] && std::find(object_classes_.begin(), object_classes_.end(), classes_[i]) == object_classes_.end())
      object_classes_.push_back(classes_[i]);
}

OracleDetectorConfig OracleDetectorConfig::realistic() {
  OracleDetectorConfig c;
  c.miss_probability = 0.15;
  c.box_jitter = 0.10;
  c.score_noise = 0.10;
  c.label_confusion = 0.05;
  c.false_positives = 0.3;
  return c;
}

namespace {

// The pixel box and area of one instance in the image.
struct InstanceBox {
  int x0 = 1 << 30, y0 = 1 << 30, x1 = -1, y1 = -1;
  long area = 0;
};

// The box of every non-structural instance id, row by row in runs of one id (a box grows once per
// run, not once per pixel).
std::vector<InstanceBox> instanceBoxes(const InstanceImage& instance, const std::vector<std::uint8_t>& structural) {
  const int w = instance.width(), h = instance.height();
  std::vector<InstanceBox> boxes(structural.size());
  const int ch = instance.channels();  // the id is channel 0
  for (int y = 0; y < h; ++y) {
    const auto* row = &instance.at(0, y);
    for (int x = 0; x < w;) {
      const int id = row[x * ch];
      int e = x + 1;
      while (e < w && row[e * ch] == id) ++e;
      if (id >= 0 && static_cast<std::size_t>(id) < boxes.size() && !structural[static_cast<std::size_t>(id)]) {
        InstanceBox& b = boxes[static_cast<std::size_t>(id)];
        b.x0 = std::min(b.x0, x);
        b.y0 = std::min(b.y0, y);
        b.x1 = std::max(b.x1, e - 1);
        b.y1 = std::max(b.y1, y);
        b.area += e - x;
      }
      x = e;
    }
  }
  return boxes;
}

}  // namespace

std::vector<Detection> OracleDetector::detect(const Frame& f, int frame_index) {
  const int w = f.instance.width(), h = f.instance.height();
  const std::vector<InstanceBox> boxes = instanceBoxes(f.instance, structural_);
  std::vector<Detection> out;
  for (std::size_t id = 0; id < boxes.size(); ++id) {  // instance order: deterministic
    const InstanceBox& b = boxes[id];
    if (b.area < config_.min_area_px) continue;
    const int sides = (b.x0 == 0) + (b.y0 == 0) + (b.x1 == w - 1) + (b.y1 == h - 1);
    const double score =
        (1.0 - std::exp(-static_cast<double>(b.area) / config_.area_scale_px)) * (1.0 - config_.truncation_penalty * sides / 4.0);
    if (score < config_.score_threshold) continue;
    out.push_back({static_cast<float>(b.x0), static_cast<float>(b.y0), static_cast<float>(b.x1 + 1), static_cast<float>(b.y1 + 1),
                   classes_[id], static_cast<float>(score), static_cast<std::int32_t>(id)});
  }
  const bool noisy = config_.miss_probability > 0 || config_.box_jitter > 0 || config_.score_noise > 0 ||
                     config_.label_confusion > 0 || config_.false_positives > 0;
  return noisy ? addNoise(std::move(out), w, h, frame_index) : out;
}

std::vector<Detection> OracleDetector::addNoise(std::vector<Detection> out, int w, int h, int frame_index) const {
  std::mt19937_64 rng = detectorNoiseStream(config_.seed, frame_index);
  auto uni = [&] { return static_cast<double>(rng() >> 11) * 0x1.0p-53; };
  auto gauss = [&] {  // Box–Muller: the same numbers on every standard library
    const double u1 = std::max(uni(), 1e-300), u2 = uni();
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * kPi * u2);
  };
  const std::vector<std::string>& object_classes = object_classes_;
  std::vector<Detection> noisy_out;
  for (Detection d : out) {
    const double miss = uni(), jx0 = gauss(), jy0 = gauss(), jx1 = gauss(), jy1 = gauss(), sn = gauss(), conf = uni(),
                 pick = uni();
    if (miss < config_.miss_probability) continue;
    const float bw = d.x1 - d.x0, bh = d.y1 - d.y0;
    d.x0 = std::clamp(d.x0 + static_cast<float>(jx0 * config_.box_jitter) * bw, 0.f, static_cast<float>(w - 1));
    d.y0 = std::clamp(d.y0 + static_cast<float>(jy0 * config_.box_jitter) * bh, 0.f, static_cast<float>(h - 1));
    d.x1 = std::clamp(d.x1 + static_cast<float>(jx1 * config_.box_jitter) * bw, d.x0 + 1, static_cast<float>(w));
    d.y1 = std::clamp(d.y1 + static_cast<float>(jy1 * config_.box_jitter) * bh, d.y0 + 1, static_cast<float>(h));
    d.score = static_cast<float>(std::clamp(d.score + sn * config_.score_noise, 0.0, 1.0));
    if (conf < config_.label_confusion && object_classes.size() > 1) {
      d.label = object_classes[std::min(object_classes.size() - 1, static_cast<std::size_t>(pick * object_classes.size()))];
    }
    if (d.score >= config_.score_threshold) noisy_out.push_back(d);
  }
  // Poisson number of false positives (Knuth), each a random box with a random object label.
  if (config_.false_positives > 0 && !object_classes.empty()) {
    const double limit = std::exp(-config_.false_positives);
    int n = 0;
    for (double prod = uni(); prod > limit; prod *= uni()) ++n;
    for (int i = 0; i < n; ++i) {
      Detection d;
      const double cx = uni() * w, cy = uni() * h, bw = (0.05 + 0.25 * uni()) * w, bh = (0.05 + 0.25 * uni()) * h;
      d.x0 = static_cast<float>(std::max(0.0, cx - bw / 2));
      d.y0 = static_cast<float>(std::max(0.0, cy - bh / 2));
      d.x1 = static_cast<float>(std::min<double>(w, cx + bw / 2));
      d.y1 = static_cast<float>(std::min<double>(h, cy + bh / 2));
      d.label = object_classes[std::min(object_classes.size() - 1, static_cast<std::size_t>(uni() * object_classes.size()))];
      d.score = static_cast<float>(0.2 + 0.4 * uni());
      if (d.score >= config_.score_threshold) noisy_out.push_back(d);
    }
  }
  return noisy_out;
}

}  // namespace occamview

namespace occamview {

std::unique_ptr<Detector> makeOracleDetector(const DetectorSetup& setup);
std::unique_ptr<Detector> makeOracleDetector(const DetectorSetup& setup) {
  OracleDetectorConfig dc = setup.oracle;
  if (setup.noise == "none") {
    dc.miss_probability = dc.box_jitter = dc.score_noise = dc.label_confusion = dc.false_positives = 0;
  } else if (setup.noise == "realistic") {
    const OracleDetectorConfig r = OracleDetectorConfig::realistic();
    dc.miss_probability = r.miss_probability;
    dc.box_jitter = r.box_jitter;
    dc.score_noise = r.score_noise;
    dc.label_confusion = r.label_confusion;
    dc.false_positives = r.false_positives;
  } else if (setup.noise != "custom") {
    throw ConfigError("detector.noise: '" + setup.noise + "' is not one of none | realistic | custom");
  }
  dc.score_threshold = setup.score_threshold;
  dc.seed = setup.seed;
  return std::make_unique<OracleDetector>(setup.classes, setup.structural, dc);
}

}  // namespace occamview
