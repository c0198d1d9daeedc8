#include "occamview/episode/episode_config.h"

#include <algorithm>
#include <charconv>
#include <optional>

#include "occamview/core/angles.h"
#include "occamview/core/error.h"
#include "occamview/objects/detector_registry.h"
#include "occamview/objects/proxy_localisation.h"
#include "occamview/planning/planner_registry.h"
#include "occamview/selection/selector_registry.h"

namespace occamview {

int EpisodeConfig::maxBudget() const { return budgets.empty() ? 0 : *std::max_element(budgets.begin(), budgets.end()); }

PinholeCamera EpisodeConfig::camera() const { return PinholeCamera::fromHfov(width, height, degToRad(hfov_deg)); }

SimulatorConfig EpisodeConfig::simulatorConfig() const {
  SimulatorConfig s;
  s.camera = camera();
  s.num_threads = num_threads;
  s.supersample = supersample;
  return s;
}

namespace {
// "WxH" → {W, H}; nullopt when the text is not of that form.
std::optional<std::pair<int, int>> parseResolution(const std::string& text) {
  const auto x = text.find('x');
  if (x == std::string::npos || x == 0 || x + 1 >= text.size()) return std::nullopt;
  int w = 0, h = 0;
  const char* b = text.data();
  const auto rw = std::from_chars(b, b + x, w);
  const auto rh = std::from_chars(b + x + 1, b + text.size(), h);
  if (rw.ec != std::errc{} || rw.ptr != b + x || rh.ec != std::errc{} || rh.ptr != b + text.size()) return std::nullopt;
  return std::make_pair(w, h);
}
}  // namespace

PinholeCamera EpisodeConfig::detectorCamera() const {
  if (detector_resolution == "sensor") return camera();
  const auto wh = parseResolution(detector_resolution);
  if (!wh) throw ConfigError("detector.resolution: '" + detector_resolution + "' is not sensor or WxH (e.g. 1200x680)");
  return PinholeCamera::fromHfov(wh->first, wh->second, degToRad(hfov_deg));
}

DetectorSetup detectorSetup(const EpisodeConfig& c) {
  DetectorSetup d;
  d.queries = c.queries;
  // With confirmation the detector returns its low-score tail too; the memory holds it tentatively.
  d.score_threshold =
      c.memory.confirms() ? std::min(c.detector.score_threshold, c.memory.confirm_floor) : c.detector.score_threshold;
  d.segments = c.segments;
  d.parts = c.detector_union;
  d.noise = c.detector_noise;
  d.oracle = c.detector;
  d.model_path = c.detector_model;
  d.command = c.detector_command;
  d.timeout_s = c.detector_timeout_s;
  d.seed = c.seed;
  return d;
}

ObjectMemoryConfig objectMemoryConfig(const EpisodeConfig& c) {
  ObjectMemoryConfig m = c.memory;
  m.detection_threshold = c.detector.score_threshold;
  return m;
}

void EpisodeConfig::validate() const {
  // Strategy names: each checked against its registry, whose error lists the registered names.
  selectorRegistry().check(method);
  plannerRegistry().check(planner);
  detectorRegistry().check(detector_type);
  proxyLocalisationRegistry().check(proxy_variant);
  const bool detects = selectorRegistry().create(method, SelectorSetup{})->needsObjectMemory();
  if (detection_every < 1) throw ConfigError("detection_every: " + std::to_string(detection_every) + " is not >= 1");
  if (!(smoother.max_step_m > 0))
    throw ConfigError("smoother.max_step_m: " + std::to_string(smoother.max_step_m) + " is not > 0");
  if (!(smoother.max_rotation_deg > 0)) {
    throw ConfigError("smoother.max_rotation_deg: " + std::to_string(smoother.max_rotation_deg) + " is not > 0");
  }
  occamview.validate();
  auto oneOf = [](const std::string& v, const std::vector<std::string>& ok, const char* key) {
    if (std::find(ok.begin(), ok.end(), v) != ok.end()) return;
    std::string all;
    for (const auto& o : ok) all += (all.empty() ? "" : " | ") + o;
    throw ConfigError(std::string(key) + ": '" + v + "' is not one of " + all);
  };
  oneOf(detector_noise, {"none", "realistic", "custom"}, "detector.noise");
  oneOf(detector_vocabulary, {"all", "coco"}, "detector.vocabulary");
  oneOf(memory.associate, {"label", "any"}, "memory.associate");
  if (memory.confirm_views < 0 || memory.confirm_views > 1000)
    throw ConfigError("memory.confirm_views: " + std::to_string(memory.confirm_views) + " is not in 0..1000");
  if (!(memory.confirm_floor > 0 && memory.confirm_floor <= 1))
    throw ConfigError("memory.confirm_floor: " + std::to_string(memory.confirm_floor) + " is not in (0, 1]");
  if (supersample < 1 || supersample > 8)
    throw ConfigError("sim.supersample: " + std::to_string(supersample) + " is not in 1..8");
  if (detector_resolution != "sensor") {
    const auto wh = parseResolution(detector_resolution);
    if (!wh || wh->first < 8 || wh->second < 8 || wh->first > 8192 || wh->second > 8192) {
      throw ConfigError("detector.resolution: '" + detector_resolution + "' is not sensor or WxH with 8..8192 pixels a side");
    }
  }
  if (detects) detectorRegistry().validate(detector_type, detectorSetup(*this));  // each detector's own checks
  if (!(detector_timeout_s > 0)) throw ConfigError("detector.timeout_s: " + std::to_string(detector_timeout_s) + " is not > 0");
  if (budgets.empty()) throw ConfigError("budgets: at least one budget is required");
  for (int b : budgets) {
    if (b < 1) throw ConfigError("budgets: " + std::to_string(b) + " is not >= 1");
    if (b > kMaxBudget) {
      throw ConfigError("budgets: " + std::to_string(b) + " is more than " + std::to_string(kMaxBudget) +
                        " frames (an episode keeps every pose and keyframe in memory; the paper's budgets are 40 to 200)");
    }
  }
  std::vector<int> sorted = budgets;
  std::sort(sorted.begin(), sorted.end());
  if (std::adjacent_find(sorted.begin(), sorted.end()) != sorted.end()) throw ConfigError("budgets: a budget is repeated");
  if (width < 8 || height < 8)
    throw ConfigError("width/height: " + std::to_string(width) + "x" + std::to_string(height) + " is too small");
  if (!(hfov_deg > 1 && hfov_deg < 179)) throw ConfigError("hfov_deg: " + std::to_string(hfov_deg) + " is not in (1, 179)");
  if (mapping_every < 1) throw ConfigError("mapping_every: " + std::to_string(mapping_every) + " is not >= 1");
  if (keyframe_every < 1) throw ConfigError("keyframe_every: " + std::to_string(keyframe_every) + " is not >= 1");
  if (post_refine_iterations < 0)
    throw ConfigError("post_refine_iterations: " + std::to_string(post_refine_iterations) + " is < 0");
  if (look_around_turns < 0) throw ConfigError("look_around_turns: " + std::to_string(look_around_turns) + " is < 0");
  if (!(look_around_deg > 0 && look_around_deg <= 360))
    throw ConfigError("look_around_deg: " + std::to_string(look_around_deg) + " is not in (0, 360]");
  if (num_threads < 0) throw ConfigError("num_threads: " + std::to_string(num_threads) + " is < 0");
  if (info_gain.downscale < 1) throw ConfigError("info_gain.downscale: " + std::to_string(info_gain.downscale) + " is not >= 1");
  for (int f : compare_ig_downscales)
    if (f < 1 || f > 64) throw ConfigError("info_gain.compare_downscales: " + std::to_string(f) + " is not in 1..64");
  if (rrt.max_iterations < 1) throw ConfigError("rrt.max_iterations: " + std::to_string(rrt.max_iterations) + " is not >= 1");
  grid.validate();
  mapper.raster.validate("mapper.raster.");
  candidates.validate();
  eval.validate();
}

}  // namespace occamview
