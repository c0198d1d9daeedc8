#pragma once
// Private to the episode module: the table of every config field, walked by the YAML reader
// (config_read.cpp) and the JSON and commented-YAML writers (config_write.cpp).

#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "occamview/episode/episode_config.h"
#include "occamview/objects/detector_registry.h"
#include "occamview/objects/proxy_localisation.h"
#include "occamview/planning/planner_registry.h"
#include "occamview/selection/selector_registry.h"

namespace occamview::config_fields {

/// An enum-valued field with the names it is read and written as.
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

// "a = what a is | b = what b is" for the strategies of a registry.
template <typename R>
std::string strategiesDoc(const R& registry) {
  std::string s;
  for (const auto& e : registry.entries()) s += (s.empty() ? "" : " | ") + e.name + " = " + e.description;
  return s;
}

// Every field of the config, once: the YAML reader, the JSON writer and the commented YAML
// reference all walk this list, so none of them can forget a field.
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
  v("memory.associate", c.memory.associate,
    "label (same label within δ_merge) | any (nearest within δ_merge whatever the label; keeps the best label)");
  v("memory.confirm_views", c.memory.confirm_views,
    "0/1: off; N ≥ 2: detections in [confirm_floor, η_det) are tentative until N views agree on their place");
  v("memory.confirm_floor", c.memory.confirm_floor, "confirmation: the lowest score kept (the detector's threshold then)");
  v("detector.union", c.detector_union, "union: the detectors combined, e.g. [yolov8, segments] (each with these settings)");
  v("detector.segments.max_planes", c.segments.max_planes, "segments: planes fitted per frame, at most");
  v("detector.segments.hypotheses", c.segments.hypotheses, "segments: plane hypotheses per plane (evenly spread pixels)");
  v("detector.segments.sample_step", c.segments.sample_step, "segments: hypotheses scored on every n-th pixel in x and y");
  v("detector.segments.plane_distance_m", c.segments.plane_distance_m, "segments: on a plane within this + rel · depth");
  v("detector.segments.plane_distance_rel", c.segments.plane_distance_rel, "segments: … the depth-proportional part");
  v("detector.segments.plane_normal_deg", c.segments.plane_normal_deg, "segments: … and with a normal within this angle");
  v("detector.segments.axis_tolerance_deg", c.segments.axis_tolerance_deg,
    "segments: structure is horizontal or vertical within this angle");
  v("detector.segments.min_plane_share", c.segments.min_plane_share, "segments: structure holds this share of valid pixels");
  v("detector.segments.max_beyond_share", c.segments.max_beyond_share,
    "segments: … and at most this share of them is measured beyond it (doorways, windows)");
  v("detector.segments.beyond_margin_m", c.segments.beyond_margin_m, "segments: beyond starts this far behind the plane");
  v("detector.segments.connect_distance_m", c.segments.connect_distance_m,
    "segments: neighbours join when their depths differ by ≤ this + rel · depth");
  v("detector.segments.connect_distance_rel", c.segments.connect_distance_rel, "segments: … the depth-proportional part");
  v("detector.segments.connect_color", c.segments.connect_color, "segments: … and colours within this per channel (0: off)");
  v("detector.segments.min_pixels", c.segments.min_pixels, "segments: a segment needs this many pixels");
  v("detector.segments.merge_gap_m", c.segments.merge_gap_m,
    "segments: neighbouring segments whose world boxes come this close join (one object's parts)");
  v("detector.segments.merge_color", c.segments.merge_color, "segments: … and mean colours within this (0: off)");
  v("detector.segments.hole_bridge_px", c.segments.hole_bridge_px, "segments: neighbours across this many pixels without depth");
  v("detector.segments.min_size_m", c.segments.min_size_m, "segments: its largest world side is at least this");
  v("detector.segments.max_size_m", c.segments.max_size_m, "segments: … and at most this (else left-over structure)");
  v("detector.segments.area_scale_px", c.segments.area_scale_px, "segments: score = (1 − exp(−pixels / this)) · …");
  v("detector.segments.border_penalty", c.segments.border_penalty, "segments: … · (1 − this · share of outline on the border)");
  v("detector.segments.hole_penalty", c.segments.hole_penalty, "segments: … · (1 − this · share of outline at missing depth)");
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

/// "a.b.c" → {"a", "b", "c"}.
inline std::vector<std::string> splitPath(const std::string& key) {
  std::vector<std::string> parts;
  std::stringstream ss(key);
  for (std::string p; std::getline(ss, p, '.');) parts.push_back(p);
  return parts;
}

}  // namespace occamview::config_fields
