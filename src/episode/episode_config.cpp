#include "occamview/episode/episode_config.h"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <charconv>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <optional>
#include <set>
#include <sstream>

#include "occamview/core/angles.h"
#include "occamview/core/error.h"
#include "occamview/objects/detector_registry.h"
#include "occamview/objects/onnx_detector.h"
#include "occamview/objects/proxy_localisation.h"
#include "occamview/planning/planner_registry.h"
#include "occamview/selection/selector_registry.h"

namespace occamview {

namespace {

template <typename E>
struct EnumField {
  E& value;
  std::vector<std::pair<std::string, E>> names;
  std::string name() const {
    for (const auto& [n, e] : names)
      if (e == value) return n;
    return "?";
  }
};

// Every field of the config, once: the YAML reader, the JSON writer and the commented YAML
// reference all walk this list, so none of them can forget a field.
// "a = what a is | b = what b is" for the strategies of a registry.
template <typename R>
std::string strategiesDoc(const R& registry) {
  std::string s;
  for (const auto& e : registry.entries()) s += (s.empty() ? "" : " | ") + e.name + " = " + e.description;
  return s;
}

// Longer than 80 lines: the table of every setting, one line each (name, field, meaning), read by
// the YAML loader, --set, --print-config and config.json alike.
template <typename V>
void visitFields(EpisodeConfig& c, V&& v) {
  static const std::string method_doc = "view selector: " + strategiesDoc(selectorRegistry());
  static const std::string planner_doc = "path planner: " + strategiesDoc(plannerRegistry());
  static const std::string detector_doc = strategiesDoc(detectorRegistry());
  static const std::string proxy_doc = "proxy localisation: " + strategiesDoc(proxyLocalisationRegistry());
  v("method", c.method, method_doc.c_str());
  v("planner", c.planner, planner_doc.c_str());
  v("budgets", c.budgets, "frame budgets evaluated; one run goes to the largest");
  v("seed", c.seed, "seed of every random choice (keyframe window, RRT samples)");
  v("num_threads", c.num_threads, "OpenMP threads of every module; 0 = OpenMP default. Results do not depend on it");
  v("width", c.width, "sensor width, px (docs/backbone.md §1 CPU deviation: 300 = a quarter of ActiveGAMER's 1200)");
  v("height", c.height, "sensor height, px (170; ActiveGAMER 680)");
  v("hfov_deg", c.hfov_deg, "horizontal field of view, degrees (ActiveGAMER 90)");
  v("sim.supersample", c.supersample,
    "colour = box-filtered mean of n×n rays per pixel (1: one ray); depth and instance stay at the pixel centre");
  v("mapping_every", c.mapping_every, "map and grid update at frame 0, when (t+1) % this == 0, and at planning frames");
  v("keyframe_every", c.keyframe_every, "a keyframe every this many frames (frame 0 included, planning frames never)");
  v("post_refine_iterations", c.post_refine_iterations,
    "mapping iterations on stored keyframes per frame once the last stage's pool is empty (ActiveGAMER: 60)");
  v("look_around_turns", c.look_around_turns,
    "deviation: when the pool is empty, turn in place up to this many times before it counts as dry");
  v("look_around_deg", c.look_around_deg, "angle of one look-around turn (about world z, max_rotation per frame)");
  v("save_maps", c.save_maps, "write map_fB.ply (Inria 3DGS PLY) at each budget");
  v("save_labels", c.save_labels, "write coverage_fB.ply (GT points covered / missing) at each budget");
  v("grid.voxel_size_m", c.grid.voxel_size_m, "occupancy voxel edge");
  v("grid.margin_m", c.grid.margin_m, "grid margin around the scene bounds");
  v("grid.surface_dist_m", c.grid.surface_dist_m, "free when d − z > this (0.5 rooms, 0.3 large homes)");
  v("grid.occupied_band_m", c.grid.occupied_band_m, "occupied when |d − z| < this");
  v("grid.shell",
    EnumField<ShellRule>{c.grid.shell, {{"activegamer", ShellRule::kActiveGamer}, {"resolve", ShellRule::kResolve}}},
    "the layer in front of surfaces: activegamer (stays unknown) | resolve (free-near-surface)");
  v("grid.integrator",
    EnumField<IntegratorType>{c.grid.integrator,
                              {{"projective", IntegratorType::kProjective}, {"raycast", IntegratorType::kRaycast}}},
    "projective (ActiveGAMER's voxel projection) | raycast (3D DDA, same labels)");
  v("mapper.iterations", c.mapper.iterations, "optimisation iterations per mapping call");
  v("mapper.window_pixels", c.mapper.window_pixels, "valid-depth pixels sampled for the keyframe overlap test");
  v("mapper.window_random_keyframes", c.mapper.window_random_keyframes,
    "overlapping keyframes kept at random (+ last + current)");
  v("mapper.overlap_border_px", c.mapper.overlap_border_px, "border of a keyframe ignored in the overlap test");
  v("mapper.densify_downscale", c.mapper.densify_downscale, "densification image = every n-th pixel (2: half resolution)");
  v("mapper.densify_silhouette", c.mapper.densify_silhouette, "add Gaussians where S < this");
  v("mapper.densify_depth_factor", c.mapper.densify_depth_factor, "… or where D̂ > D and |D − D̂| > factor · median");
  v("mapper.initial_opacity", c.mapper.initial_opacity, "opacity of new Gaussians");
  v("mapper.prune_opacity", c.mapper.prune_opacity, "prune opacity below this");
  v("mapper.prune_scale_factor", c.mapper.prune_scale_factor, "prune scale above this · scene radius");
  v("mapper.lr_means", c.mapper.lr_means, "Adam learning rate, means");
  v("mapper.lr_rgb", c.mapper.lr_rgb, "Adam learning rate, colours");
  v("mapper.lr_opacity", c.mapper.lr_opacity, "Adam learning rate, opacity logits");
  v("mapper.lr_log_scale", c.mapper.lr_log_scale, "Adam learning rate, log-scales");
  v("mapper.loss.color", c.mapper.loss.color, "weight of the colour term");
  v("mapper.loss.ssim_lambda", c.mapper.loss.ssim_lambda, "share of (1 − SSIM) in the colour term");
  v("mapper.loss.depth", c.mapper.loss.depth, "weight of the masked L1 depth term");
  v("mapper.raster.near_m", c.mapper.raster.near_m, "Gaussians with view z ≤ this are culled");
  v("mapper.raster.alpha_max", c.mapper.raster.alpha_max, "α = min(alpha_max, o·G)");
  v("mapper.raster.alpha_min", c.mapper.raster.alpha_min, "skip α below this");
  v("mapper.raster.t_min", c.mapper.raster.t_min, "stop compositing when T falls below this");
  v("mapper.raster.sigma_extent", c.mapper.raster.sigma_extent, "footprint radius in standard deviations");
  v("mapper.raster.dilation_px2", c.mapper.raster.dilation_px2, "EWA low-pass added to the 2D covariance, px²");
  v("candidates.stages", c.candidates.stages,
    "coarse-to-fine lattice stages: lattice_m, heights_m above each floor, views per location");
  v("candidates.floor_levels_z_m", c.candidates.floor_levels_z_m,
    "floor heights of the levels (used when floor_levels_from_scene is false)");
  v("candidates.prune_fraction", c.candidates.prune_fraction,
    "drop candidates with IG below this share of the IG render's pixels");
  v("floor_levels_from_scene", c.floor_levels_from_scene,
    "take the floor levels from the scene's rooms (bounds' z-min without rooms)");
  v("info_gain.downscale", c.info_gain.downscale, "IG render = sensor / this in each axis (4: 43×75)");
  v("info_gain.compare_downscales", c.compare_ig_downscales,
    "analysis: also log the geo-floor IG at these downscales would give, same pool and map (planning.jsonl ig_resolution)");
  v("rrt.node_step_voxels", c.rrt.node_step_voxels, "RRT nodes every this many voxels along an extension");
  v("rrt.max_extension_voxels", c.rrt.max_extension_voxels, "one extension goes at most this far");
  v("rrt.max_iterations", c.rrt.max_iterations, "then the target is unreachable and leaves the pool");
  v("rrt.clearance_m", c.rrt.collision.clearance_m, "minimum distance to any OCC/UNK voxel box");
  v("rrt.check_step_voxels", c.rrt.collision.check_step_voxels, "segment collision sampling step");
  v("rrt.start_unknown_exempt_m", c.rrt.collision.start_unknown_exempt_m, "UNK within this of the start does not block");
  v("smoother.max_step_m", c.smoother.max_step_m, "≤ this translation per frame");
  v("smoother.max_rotation_deg", c.smoother.max_rotation_deg, "≤ this rotation per frame");
  v("smoother.long_path_positions", c.smoother.long_path_positions, "longer paths turn to travel, follow, turn to goal");
  v("smoother.turn_steps", c.smoother.turn_steps, "frames of each of those turns");
  v("eval.gt_density_per_m2", c.eval.gt_density_per_m2,
    "GT points per m² of mesh area for Completion and C.R. (0: eval.gt_points of them)");
  v("eval.gt_points", c.eval.gt_points, "GT points sampled evenly over the mesh area when gt_density_per_m2 is 0");
  v("eval.accuracy", c.eval.accuracy, "surface (map point → GT mesh, exact) | samples (→ nearest GT sample, NICE-SLAM's)");
  v("eval.gt_seed", c.eval.gt_seed, "seed of the GT sampling and nothing else (same GT for every run)");
  v("eval.completion_threshold_m", c.eval.completion_threshold_m, "Completion Ratio threshold");
  v("eval.thin_voxel_m", c.eval.thin_voxel_m, "reconstruction points: Gaussian centres, one per voxel of this");
  v("eval.observable_voxel_m", c.eval.observable_voxel_m, "voxel of the GT free-space flood fill");
  v("eval.observable_range_m", c.eval.observable_range_m, "a viewpoint sees at most this far");
  v("eval.viewpoint_spacing_m", c.eval.viewpoint_spacing_m, "lattice of the dense viewpoint set");
  v("eval.viewpoint_tests", c.eval.viewpoint_tests, "nearest lattice viewpoints tried per GT point");
  v("eval.render_views", c.eval.render_views, "held-out views for PSNR / SSIM / depth L1");
  v("eval.render_seed", c.eval.render_seed, "seed of the held-out views (same for every run)");
  v("detection_every", c.detection_every, "K (eq. 3): detect on a frame when this many frames arrived since the last detection");
  v("detect_first_frame", c.detect_first_frame,
    "detect on frame 0, before the first planning step (false: the first step's memory is empty)");
  v("detect_along_path", c.detect_along_path, "detect every K frames along paths too (false: only at planning steps)");
  v("detector.resolution", c.detector_resolution,
    "frames the detector sees: sensor | WxH (rendered for it alone, same pose and fov; e.g. 1200x680)");
  v("detector.vocabulary", c.detector_vocabulary,
    "oracle: all (every object class) | coco (only classes a COCO detector can name)");
  v("detector.type", c.detector_type, detector_doc.c_str());
  v("detector.noise", c.detector_noise, "oracle noise: none | realistic (preset) | custom (the fields below)");
  v("detector.model", c.detector_model,
    "yolox, yolov8: path of the ONNX model (required for them; e.g. ../shared/models/yolox_nano.onnx)");
  v("detector.command", c.detector_command, "external: command started with /bin/sh -c, JSON lines on stdin/stdout");
  v("detector.timeout_s", c.detector_timeout_s, "external: a reply slower than this is logged and counts as no detections");
  v("detector.queries", c.queries, "vocabulary Q: query words (empty: every non-structural class the detector knows)");
  v("detector.miss_probability", c.detector.miss_probability, "custom noise: a true box is missed with this probability");
  v("detector.box_jitter", c.detector.box_jitter, "custom noise: box edges move by N(0, this · box size)");
  v("detector.score_noise", c.detector.score_noise, "custom noise: score += N(0, this)");
  v("detector.label_confusion", c.detector.label_confusion,
    "custom noise: the label becomes another object class with this probability");
  v("detector.false_positives", c.detector.false_positives, "custom noise: mean spurious boxes per frame");
  v("dump_planning_dir", c.dump_planning_dir,
    "non-empty: write everything each selection used, one JSON per planning step (README: schema)");
  v("occamview.proxy_variant", c.proxy_variant, proxy_doc.c_str());
  v("detector.min_area_px", c.detector.min_area_px, "oracle: an instance needs this many visible pixels");
  v("detector.area_scale_px", c.detector.area_scale_px,
    "oracle score = (1 − exp(−area / this)) · (1 − truncation_penalty · border sides / 4)");
  v("detector.truncation_penalty", c.detector.truncation_penalty, "oracle: score loss of a box touching all four image borders");
  v("detector.score_threshold", c.detector.score_threshold, "η_det (eq. 3): detections below this are dropped");
  v("memory.min_valid_pixels", c.memory.min_valid_pixels, "a detection needs this many valid depth pixels in its box");
  v("memory.center_fraction", c.memory.center_fraction, "the object depth d_c = median depth of this central share of the box");
  v("memory.depth_band_min_m", c.memory.depth_band_min_m, "kept: |depth − d_c| ≤ half the box's metric size, at least this");
  v("memory.depth_band_max_m", c.memory.depth_band_max_m, "… and at most this");
  v("memory.merge_distance_m", c.memory.merge_distance_m, "δ_merge: same label and centroids closer than this merge");
  v("occamview.lambda", c.occamview.lambda, "λ (eq. 10): weight of the normalised proxy coverage");
  v("occamview.tau", c.occamview.tau, "τ (eq. 12): geo-floor, share of the best normalised IG_geo");
  v("occamview.tau_conf", c.occamview.tau_conf, "τ_conf (eq. 9): objects with a lower weight are not used");
  v("occamview.normalisation",
    EnumField<ScoreNormalisation>{c.occamview.normalisation,
                                  {{"max", ScoreNormalisation::kMax}, {"minmax", ScoreNormalisation::kMinMax}}},
    "normalisation of IG_geo and AC over the candidates: max (x / max) | minmax");
  v("occamview.near_m", c.occamview.near_m, "frustum near plane of eq. 9");
  v("occamview.far_m", c.occamview.far_m, "frustum far plane of eq. 9");
  v("occamview.occlusion", c.occamview.occlusion, "false: vis ≡ 1 (ablation no-occlusion)");
  v("occamview.outward", c.occamview.outward, "false: outward test ≡ 1 (ablation no-outward)");
  v("occamview.prune", c.occamview.prune,
    "true: exact AC only where the choice needs it (same choice, reason and ACs as false, which scores every candidate)");
  v("occamview.proxy.padding_m", c.occamview.proxy.padding_m, "h_j = clamp(r_j / 2 + padding, h_min, h_max)");
  v("occamview.proxy.h_min_m", c.occamview.proxy.h_min_m, "lower bound of the proxy half-extent");
  v("occamview.proxy.h_max_m", c.occamview.proxy.h_max_m, "upper bound of the proxy half-extent");
}

std::vector<std::string> splitPath(const std::string& key) {
  std::vector<std::string> parts;
  std::stringstream ss(key);
  for (std::string p; std::getline(ss, p, '.');) parts.push_back(p);
  return parts;
}

std::string yamlQuoted(const std::string& s) {  // a YAML double-quoted scalar
  std::string q = "\"";
  for (char ch : s) {
    const auto u = static_cast<unsigned char>(ch);
    if (ch == '"' || ch == '\\') {
      q += '\\';
      q += ch;
    } else if (u < 0x20 || u == 0x7f) {  // control characters escaped: a raw newline would fold to a space
      char esc[8];
      std::snprintf(esc, sizeof esc, "\\x%02x", u);
      q += esc;
    } else {
      q += ch;
    }
  }
  return q + "\"";
}

std::string numberText(double v) {
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  std::string s(buf, r.ptr);
  if (s.find_first_of(".e") == std::string::npos && s.find("inf") == std::string::npos) s += ".0";
  return s;
}

// --- YAML reading ---
struct YamlReader {
  const YAML::Node& root;
  const std::string& what;
  std::set<std::string>& known;

  // const lookups only: operator= on a yaml-cpp node rewrites the node it refers to, so walk with reset().
  std::optional<YAML::Node> find(const std::string& key) const {
    YAML::Node n;
    n.reset(root);
    for (const auto& p : splitPath(key)) {
      if (!n.IsMap()) return std::nullopt;
      const YAML::Node& cn = n;
      const YAML::Node next = cn[p];
      if (!next.IsDefined()) return std::nullopt;
      n.reset(next);
    }
    return n;
  }
  [[noreturn]] void bad(const std::string& key, const YAML::Node& n, const char* expected) const {
    std::string text;
    try {
      YAML::Emitter e;
      e << YAML::Flow << n;
      text = e.c_str();
    } catch (...) {
      text = "?";
    }
    throw ConfigError(what + ": " + key + ": '" + text + "' is not " + expected);
  }
  template <typename T>
  T scalar(const std::string& key, const YAML::Node& n, const char* expected) const {
    if (!n.IsScalar()) bad(key, n, expected);
    try {
      T v = n.as<T>();
      if constexpr (std::is_same_v<T, std::string>) {
        // config.json and the planning log are JSON: a string must be UTF-8 (the test is JSON's own).
        try {
          (void)nlohmann::json(v).dump();
        } catch (const nlohmann::json::exception&) {
          throw ConfigError(what + ": " + key + ": not valid UTF-8 text");
        }
      }
      return v;
    } catch (const YAML::Exception&) {
      bad(key, n, expected);
    }
  }
  void operator()(const std::string& key, int& f, const char*) {
    known.insert(key);
    if (auto n = find(key)) f = scalar<int>(key, *n, "an integer");
  }
  void operator()(const std::string& key, double& f, const char*) {
    known.insert(key);
    if (auto n = find(key)) f = scalar<double>(key, *n, "a number");
  }
  void operator()(const std::string& key, std::uint64_t& f, const char*) {
    known.insert(key);
    if (auto n = find(key)) f = scalar<std::uint64_t>(key, *n, "a non-negative integer");
  }
  void operator()(const std::string& key, bool& f, const char*) {
    known.insert(key);
    if (auto n = find(key)) f = scalar<bool>(key, *n, "true or false");
  }
  void operator()(const std::string& key, std::string& f, const char*) {
    known.insert(key);
    if (auto n = find(key)) f = scalar<std::string>(key, *n, "a string");
  }
  template <typename T>
  void list(const std::string& key, std::vector<T>& f, const char* expected) {
    known.insert(key);
    const auto found = find(key);
    if (!found) return;
    const YAML::Node& n = *found;
    if (!n.IsSequence()) bad(key, n, expected);
    std::vector<T> out;
    for (std::size_t i = 0; i < n.size(); ++i) out.push_back(scalar<T>(key + "[" + std::to_string(i) + "]", n[i], expected));
    f = out;
  }
  void operator()(const std::string& key, std::vector<int>& f, const char*) { list(key, f, "a list of integers"); }
  void operator()(const std::string& key, std::vector<double>& f, const char*) { list(key, f, "a list of numbers"); }
  void operator()(const std::string& key, std::vector<std::string>& f, const char*) { list(key, f, "a list of strings"); }
  template <typename E>
  void operator()(const std::string& key, EnumField<E> f, const char*) {
    known.insert(key);
    const auto n = find(key);
    if (!n) return;
    const auto s = scalar<std::string>(key, *n, "a string");
    std::string choices;
    for (const auto& [name, e] : f.names) {
      if (name == s) {
        f.value = e;
        return;
      }
      choices += (choices.empty() ? "" : " | ") + name;
    }
    throw ConfigError(what + ": " + key + ": '" + s + "' is not one of " + choices);
  }
  void operator()(const std::string& key, std::vector<CandidateStage>& f, const char*) {
    known.insert(key);
    const auto found = find(key);
    if (!found) return;
    const YAML::Node& n = *found;
    if (!n.IsSequence()) bad(key, n, "a list of stages");
    std::vector<CandidateStage> out;
    for (std::size_t i = 0; i < n.size(); ++i) {
      const std::string at = key + "[" + std::to_string(i) + "]";
      const YAML::Node s = n[i];
      if (!s.IsMap()) bad(at, s, "a map {lattice_m, heights_m, views}");
      CandidateStage st;
      for (const auto& kv : s) {
        const auto k = kv.first.as<std::string>();
        if (k == "lattice_m")
          st.lattice_m = scalar<double>(at + ".lattice_m", kv.second, "a number");
        else if (k == "views")
          st.views = scalar<int>(at + ".views", kv.second, "an integer");
        else if (k == "heights_m") {
          if (!kv.second.IsSequence()) bad(at + ".heights_m", kv.second, "a list of numbers");
          st.heights_m.clear();
          for (std::size_t j = 0; j < kv.second.size(); ++j)
            st.heights_m.push_back(scalar<double>(at + ".heights_m", kv.second[j], "a number"));
        } else {
          throw ConfigError(what + ": " + at + "." + k + ": unknown key (lattice_m, heights_m, views)");
        }
      }
      out.push_back(st);
    }
    f = out;
  }
};

void collectLeaves(const YAML::Node& n, const std::string& prefix, std::vector<std::string>& out) {
  if (n.IsMap()) {
    for (const auto& kv : n) {
      const auto k = kv.first.as<std::string>();
      collectLeaves(kv.second, prefix.empty() ? k : prefix + "." + k, out);
    }
  } else {
    out.push_back(prefix);
  }
}

// --- JSON writing ---
struct JsonWriter {
  nlohmann::json& j;
  nlohmann::json::json_pointer ptr(const std::string& key) const {
    std::string p;
    for (const auto& part : splitPath(key)) p += "/" + part;
    return nlohmann::json::json_pointer(p);
  }
  template <typename T>
  void operator()(const std::string& key, T& f, const char*) {
    j[ptr(key)] = f;
  }
  template <typename E>
  void operator()(const std::string& key, EnumField<E> f, const char*) {
    j[ptr(key)] = f.name();
  }
  void operator()(const std::string& key, std::vector<CandidateStage>& f, const char*) {
    nlohmann::json a = nlohmann::json::array();
    for (const auto& s : f) a.push_back({{"lattice_m", s.lattice_m}, {"heights_m", s.heights_m}, {"views", s.views}});
    j[ptr(key)] = a;
  }
};

// --- commented YAML writing ---
// Collects every field, then writes each section once, in the order of first appearance (fields
// of one section need not be adjacent in visitFields).
struct YamlWriter {
  struct Entry {
    std::vector<std::string> parts;
    std::string value, doc;
  };
  std::vector<Entry> entries;
  void line(const std::string& key, const std::string& value, const char* doc) {
    entries.push_back({splitPath(key), value, doc});
  }
  /// The entries whose path starts with `prefix`, grouped by their next component.
  void write(std::ostream& out, const std::vector<std::string>& prefix) const {
    std::vector<std::string> done;  // sub-sections already written at this level
    const std::size_t depth = prefix.size();
    for (const auto& e : entries) {
      if (e.parts.size() <= depth || !std::equal(prefix.begin(), prefix.end(), e.parts.begin())) continue;
      const std::string indent(2 * depth, ' ');
      if (e.parts.size() == depth + 1) {
        out << indent << e.parts.back() << ": " << e.value << "  # " << e.doc << "\n";
        continue;
      }
      const std::string& section = e.parts[depth];
      if (std::find(done.begin(), done.end(), section) != done.end()) continue;
      done.push_back(section);
      out << indent << section << ":\n";
      std::vector<std::string> sub = prefix;
      sub.push_back(section);
      write(out, sub);
    }
  }
  void operator()(const std::string& key, int& f, const char* doc) { line(key, std::to_string(f), doc); }
  void operator()(const std::string& key, std::uint64_t& f, const char* doc) { line(key, std::to_string(f), doc); }
  void operator()(const std::string& key, double& f, const char* doc) { line(key, numberText(f), doc); }
  void operator()(const std::string& key, bool& f, const char* doc) { line(key, f ? "true" : "false", doc); }
  void operator()(const std::string& key, std::string& f, const char* doc) { line(key, yamlQuoted(f), doc); }
  template <typename T>
  void operator()(const std::string& key, std::vector<T>& f, const char* doc) {
    std::string s = "[";
    for (std::size_t i = 0; i < f.size(); ++i) {
      if constexpr (std::is_same_v<T, double>)
        s += (i ? ", " : "") + numberText(f[i]);
      else if constexpr (std::is_same_v<T, std::string>)
        s += (i ? ", " : "") + yamlQuoted(f[i]);
      else
        s += (i ? ", " : "") + std::to_string(f[i]);
    }
    line(key, s + "]", doc);
  }
  template <typename E>
  void operator()(const std::string& key, EnumField<E> f, const char* doc) {
    line(key, f.name(), doc);
  }
  void operator()(const std::string& key, std::vector<CandidateStage>& f, const char* doc) {
    std::string s = "[";
    for (std::size_t i = 0; i < f.size(); ++i) {
      s += (i ? ", " : "");
      s += "{lattice_m: " + numberText(f[i].lattice_m) + ", heights_m: [";
      for (std::size_t k = 0; k < f[i].heights_m.size(); ++k) s += (k ? ", " : "") + numberText(f[i].heights_m[k]);
      s += "], views: " + std::to_string(f[i].views) + "}";
    }
    line(key, s + "]", doc);
  }
};

}  // namespace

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
  if (supersample < 1 || supersample > 8)
    throw ConfigError("sim.supersample: " + std::to_string(supersample) + " is not in 1..8");
  if (detector_resolution != "sensor") {
    const auto wh = parseResolution(detector_resolution);
    if (!wh || wh->first < 8 || wh->second < 8 || wh->first > 8192 || wh->second > 8192) {
      throw ConfigError("detector.resolution: '" + detector_resolution + "' is not sensor or WxH with 8..8192 pixels a side");
    }
  }
  if (detects && detector_type == "external" && detector_command.empty()) {
    throw ConfigError("detector.command: required for detector.type external");
  }
  if (detects && (detector_type == "yolox" || detector_type == "yolov8") && detector_model.empty()) {
    throw ConfigError("detector.model: required for detector.type " + detector_type + " (the path of the ONNX model)");
  }
  if (!(detector_timeout_s > 0)) throw ConfigError("detector.timeout_s: " + std::to_string(detector_timeout_s) + " is not > 0");
  if (budgets.empty()) throw ConfigError("budgets: at least one budget is required");
  for (int b : budgets)
    if (b < 1) throw ConfigError("budgets: " + std::to_string(b) + " is not >= 1");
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

namespace {

void rejectDuplicateKeys(const YAML::Node& node, const std::string& what, const std::string& path) {
  if (node.IsMap()) {
    std::set<std::string> seen;
    for (const auto& kv : node) {
      if (!kv.first.IsScalar()) {
        throw FormatError(what + ": line " + std::to_string(kv.first.Mark().line + 1) + ": a key under '" + path +
                          "' is not a name (a list or a map used as a key)");
      }
      const std::string key = kv.first.Scalar();
      if (!seen.insert(key).second) {
        throw FormatError(what + ": line " + std::to_string(kv.first.Mark().line + 1) + ": duplicate key '" + path + key +
                          "' (a YAML file may set each key once)");
      }
      rejectDuplicateKeys(kv.second, what, path + key + ".");
    }
  } else if (node.IsSequence()) {
    for (const auto& item : node) rejectDuplicateKeys(item, what, path);
  }
}

/// The YAML text parsed, its keys checked (rejectDuplicateKeys); FormatError naming `what`.
YAML::Node loadCheckedYaml(const std::string& yaml_text, const std::string& what) {
  YAML::Node root;
  try {
    root = YAML::Load(yaml_text);
  } catch (const YAML::Exception& e) {
    throw FormatError(what + ": not valid YAML: " + e.what());
  }
  rejectDuplicateKeys(root, what, "");
  return root;
}

}  // namespace

void rejectDuplicateYamlKeys(const std::string& yaml_text, const std::string& what) { loadCheckedYaml(yaml_text, what); }

EpisodeConfig parseEpisodeConfig(const std::string& text, const std::string& what, EpisodeConfig base) {
  const YAML::Node root = loadCheckedYaml(text, what);
  if (root.IsNull()) return base;
  if (!root.IsMap()) throw FormatError(what + ": the top level is not a map of settings");
  std::set<std::string> known;
  YamlReader reader{root, what, known};
  std::vector<std::string> leaves;
  try {
    visitFields(base, reader);
    collectLeaves(root, "", leaves);
  } catch (const YAML::Exception& e) {  // anything the checks above did not name
    throw FormatError(what + ": " + e.what());
  }
  for (const auto& k : leaves) {
    if (!known.count(k)) throw ConfigError(what + ": " + k + ": unknown setting (occamview run --print-config lists them)");
  }
  return base;
}

EpisodeConfig loadEpisodeConfig(const std::string& path, EpisodeConfig base) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) throw IoError("config file " + path + " is a directory, not a YAML file");
  std::ifstream in(path);
  if (!in) throw IoError("cannot read config file " + path);
  std::stringstream ss;
  ss << in.rdbuf();
  return parseEpisodeConfig(ss.str(), path, std::move(base));
}

namespace {

// "a.b.c=value" → "a: {b: {c: value}}"
std::string setToYaml(const std::string& kv) {
  const auto eq = kv.find('=');
  if (eq == std::string::npos || eq == 0) throw ConfigError("--set: '" + kv + "' is not key=value");
  std::string key = kv.substr(0, eq), yaml;
  const std::string value = kv.substr(eq + 1);
  int depth = 0;
  for (std::size_t pos; (pos = key.find('.')) != std::string::npos; ++depth) {
    yaml += key.substr(0, pos) + ": {";
    key = key.substr(pos + 1);
  }
  yaml += key + ": " + value + std::string(static_cast<std::size_t>(depth), '}');
  return yaml;
}

}  // namespace

EpisodeConfig applySetting(const std::string& key_value, EpisodeConfig base) {
  return parseEpisodeConfig(setToYaml(key_value), "--set " + key_value, std::move(base));
}

std::string episodeConfigJson(const EpisodeConfig& c) {
  EpisodeConfig copy = c;
  nlohmann::json j = nlohmann::json::object();
  visitFields(copy, JsonWriter{j});
  return j.dump(2);
}

std::string episodeConfigYaml(const EpisodeConfig& c) {
  EpisodeConfig copy = c;
  std::ostringstream out;
  out << "# OccamView episode config: every setting with its default and meaning.\n";
  YamlWriter w;
  visitFields(copy, w);
  // The licence of an ONNX model, next to its path: what its file's metadata states.
  if (!c.detector_model.empty() && (c.detector_type == "yolox" || c.detector_type == "yolov8")) {
    const std::string licence = onnxModelLicence(c.detector_model);
    for (auto& e : w.entries) {
      if (e.parts == std::vector<std::string>{"detector", "model"}) {
        e.doc += ". Licence (the model file's metadata): " + (licence.empty() ? std::string("not stated in the file") : licence);
      }
    }
  }
  w.write(out, {});
  return out.str();
}

}  // namespace occamview
