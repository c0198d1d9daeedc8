#include "occamview/episode/episode.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <deque>
#include <filesystem>
#include <set>

#include <nlohmann/json.hpp>
#include <omp.h>

#include "occamview/core/error.h"
#include "occamview/core/file_io.h"
#include "occamview/core/ply_io.h"
#include "occamview/core/png_io.h"
#include "occamview/core/trajectory_io.h"
#include "occamview/occupancy/integrator.h"
#include "occamview/planning/rrt_planner.h"
#include "occamview/planning/trajectory_smoother.h"
#include "occamview/sim/simulator.h"
#include "occamview/objects/detector_registry.h"
#include "occamview/objects/onnx_detector.h"
#include "occamview/objects/proxy_localisation.h"
#include "occamview/planning/planner_registry.h"
#include "occamview/selection/selector_registry.h"

namespace occamview {

namespace {

using Clock = std::chrono::steady_clock;
double since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

nlohmann::json pointJson(const PointMetrics& p, bool accuracy) {
  nlohmann::json j;
  if (accuracy) j["accuracy_cm"] = p.accuracy_cm;
  if (accuracy) j["accuracy_samples_cm"] = p.accuracy_samples_cm;
  j["completion_cm"] = p.completion_cm;
  j["completion_ratio_pct"] = p.completion_ratio_pct;
  j["gt_points"] = p.gt_points;
  return j;
}

}  // namespace

EpisodeConfig resolvedEpisodeConfig(const Scene& scene, EpisodeConfig c) {
  c.validate();
  c.mapper.seed = c.seed;
  c.rrt.seed = c.seed;
  c.mapper.raster.num_threads = c.num_threads;
  c.info_gain.raster = c.mapper.raster;
  c.info_gain.num_threads = c.num_threads;
  c.grid.num_threads = c.num_threads;
  c.eval.num_threads = c.num_threads;
  if (c.floor_levels_from_scene) c.candidates.floor_levels_z_m = floorLevels(scene);
  c.candidates.validate();
  return c;
}

bool prepareRunDirectory(const std::string& dir, bool overwrite) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (!fs::exists(fs::symlink_status(dir, ec))) return true;
  if (!fs::is_directory(dir, ec)) throw ConfigError(dir + " is a file, not a run directory; nothing was written");
  if (fs::is_empty(dir, ec)) return false;
  const bool run_dir = fs::exists(fs::path(dir) / "config.json", ec) || fs::exists(fs::path(dir) / "metrics.json", ec);
  if (!run_dir) {
    throw ConfigError(dir + " holds files and is not a run directory; nothing was written (choose another output path)");
  }
  if (!overwrite) {
    throw ConfigError(dir + " is a run directory already; --overwrite (overwrite=True in Python) replaces it");
  }
  for (const auto& e : fs::directory_iterator(dir)) fs::remove_all(e.path());
  return false;
}

std::vector<double> floorLevels(const Scene& scene) {
  std::set<double> levels;
  for (const auto& r : scene.rooms) levels.insert(std::round(r.floor_z_m * 1000.0) / 1000.0);
  if (levels.empty()) levels.insert(scene.bounds_W.min.z());
  return {levels.begin(), levels.end()};
}

std::unique_ptr<ViewSelector> makeSelector(const EpisodeConfig& config) {
  return selectorRegistry().create(config.method, SelectorSetup{config.occamview, config.seed, config.num_threads});
}

std::vector<Detection> detectAtResolution(Detector& detector, const Simulator& sim, const Frame& frame,
                                          const PinholeCamera& detector_camera, int frame_index, double* render_s) {
  if (detector_camera.width == frame.camera.width && detector_camera.height == frame.camera.height) {
    return detector.detect(frame, frame_index);
  }
  const auto t0 = Clock::now();
  const Frame big = sim.render(frame.T_W_C, detector_camera);
  if (render_s) *render_s += since(t0);
  std::vector<Detection> dets = detector.detect(big, frame_index);
  const float sx = static_cast<float>(frame.camera.width) / static_cast<float>(big.camera.width);
  const float sy = static_cast<float>(frame.camera.height) / static_cast<float>(big.camera.height);
  for (auto& d : dets) {
    d.x0 *= sx;
    d.x1 *= sx;
    d.y0 *= sy;
    d.y1 *= sy;
  }
  return dets;
}

std::unique_ptr<Detector> makeDetector(const EpisodeConfig& cfg, const Scene& scene, const std::string& image_dir) {
  DetectorSetup d;
  for (const auto& o : scene.objects) {
    d.classes.push_back(o.class_name);
    // Not in the vocabulary Q (when one is given), or (detector.vocabulary coco) a class no COCO
    // detector can name: never detected, like structure.
    const bool queried = cfg.queries.empty() || std::find(cfg.queries.begin(), cfg.queries.end(), o.class_name) != cfg.queries.end();
    const bool nameable = cfg.detector_vocabulary != "coco" || cocoNameable(o.class_name);
    d.structural.push_back(o.structural || !queried || !nameable ? 1 : 0);
  }
  d.queries = cfg.queries;
  d.score_threshold = cfg.detector.score_threshold;
  d.noise = cfg.detector_noise;
  d.oracle = cfg.detector;
  d.model_path = cfg.detector_model;
  d.command = cfg.detector_command;
  d.timeout_s = cfg.detector_timeout_s;
  d.image_dir = image_dir;
  d.seed = cfg.seed;
  return detectorRegistry().create(cfg.detector_type, d);
}

std::unique_ptr<PathPlanner> makePlanner(const EpisodeConfig& config, const OccupancyGrid& grid) {
  return plannerRegistry().create(config.planner, PlannerSetup{&grid, config.rrt});
}

std::unique_ptr<ProxyLocalisation> makeProxyLocalisation(const EpisodeConfig& config, const Scene& scene) {
  ProxyLocalisationSetup p;
  for (const auto& o : scene.objects) p.instance_boxes_W.push_back(o.aabb_W);
  p.memory = config.memory;
  p.seed = config.seed;
  return proxyLocalisationRegistry().create(config.proxy_variant, p);
}

struct Episode::State {
  State(const Scene& sc, EpisodeConfig c, std::string out, std::string sdir, std::unique_ptr<ViewSelector> own)
      : external_selector(own != nullptr),
        scene(sc),
        cfg(resolvedEpisodeConfig(sc, std::move(c))),
        out_dir(std::move(out)),
        scene_dir(std::move(sdir)),
        camera(cfg.camera()),
        sim(sc, cfg.simulatorConfig()),
        detector_camera(cfg.detectorCamera()),
        grid(sc.bounds_W, cfg.grid),
        mapper(camera, cfg.mapper),
        pool(cfg.candidates),
        ig(camera, cfg.info_gain),
        planner(makePlanner(cfg, grid)),
        selector(own ? std::move(own) : makeSelector(cfg)),
        method(external_selector ? selector->name() : cfg.method),
        memory(cfg.memory) {
    if (selector->needsObjectMemory()) {
      detector = occamview::makeDetector(cfg, scene, out_dir.empty() ? std::string{} : path("detector_frames"));
      localisation = makeProxyLocalisation(cfg, scene);
    }
    selector->setProfile(&select_profile);
  }

  /// times' parts of the selection from the selector's profile.
  void syncSelectionProfile() {
    times.select_proxies = select_profile.proxies_s;
    times.select_bounds = select_profile.bounds_s;
    times.select_exact = select_profile.exact_s;
  }


  bool external_selector;  // the caller's selector, not the one cfg.method names
  const Scene& scene;
  EpisodeConfig cfg;
  std::string out_dir, scene_dir;
  PinholeCamera camera;
  Simulator sim;
  PinholeCamera detector_camera;  // detector.resolution
  OccupancyGrid grid;
  Mapper mapper;
  CandidatePool pool;
  InfoGain ig;
  std::unique_ptr<PathPlanner> planner;
  std::unique_ptr<ViewSelector> selector;
  std::string method;  // metrics.json's method
  std::function<void(const Frame&)> frame_observer;
  std::unique_ptr<Evaluator> evaluator;
  ObjectMemory memory;
  std::unique_ptr<Detector> detector;  // null when the selector needs no object memory
  std::unique_ptr<ProxyLocalisation> localisation;  // with the detector: what the selector reads
  SelectionProfile select_profile;     // the selector's select() parts
  std::vector<std::string> path_detections;
  mutable std::size_t dump_counter = 0;  // detect_along_path updates, logged at the next planning step
  int frames_since_detection = 0;
  int detections_run = 0;

  Pose current = Pose::Identity();
  std::deque<Pose> queue;
  std::vector<Pose> trajectory;
  bool dry = false;
  int look_arounds = 0;  // look-around turns since the last planned path
  int planning_steps = 0;
  double travelled_m = 0, turned_deg = 0;
  std::vector<std::string> planning_log;
  std::vector<std::string> planning_scene;  ///< planning_scene.jsonl: what the viewer draws per planned step
  std::vector<std::pair<Vec3f, Vec3f>> targets;  // chosen candidates: position, view direction
  PhaseTimes times;
  EpisodeResult result;

  std::string path(const std::string& name) const { return (std::filesystem::path(out_dir) / name).string(); }
  bool writing() const { return !out_dir.empty(); }

  void planStep(int t, const Frame& latest);
  /// The schedule of eq. 3 (EpisodeConfig: detection_every, detect_first_frame,
  /// detect_along_path): is frame t, just rendered, a detection frame?
  bool detectionDue(int t, bool planning) const {
    if (!detector) return false;
    if (t == 0 && cfg.detect_first_frame) return true;
    if (!planning && !cfg.detect_along_path) return false;
    return frames_since_detection >= cfg.detection_every;
  }
  nlohmann::json detectOn(const Frame& f, int t) {
    const auto t_det = Clock::now();
    // Boxes in the sensor frame, whose depth lifts them into the memory.
    const std::vector<Detection> dets = detectAtResolution(*detector, sim, f, detector_camera, t, &times.render);
    times.detector += since(t_det);
    const int used = memory.update(dets, f);
    frames_since_detection = 0;
    ++detections_run;
    nlohmann::json j = {{"frame", t}, {"detections", dets.size()}, {"used", used}};
    const auto errs = detector->takeErrors();
    if (!errs.empty()) j["errors"] = errs;
    return j;
  }
  /// Analysis (info_gain.compare_downscales): the geo-floor of the pool at the episode's IG
  /// resolution and at each other one, for the same pool and map. Changes nothing.
  nlohmann::json compareIgResolutions(const std::vector<double>& igs, const std::vector<Vec3d>& positions, const Vec3d& here) const {
    // The selector's own floor rule (normalisation and τ of the config); the best = the argmax.
    auto floorOf = [&](const std::vector<double>& g) {
      const auto best = static_cast<std::size_t>(std::max_element(g.begin(), g.end()) - g.begin());
      return std::make_pair(static_cast<int>(geoFloor(normaliseScores(g, cfg.occamview.normalisation), cfg.occamview.tau).size()), best);
    };
    const auto [main_floor, main_best] = floorOf(geometricGain(igs, positions, here));
    nlohmann::json out = nlohmann::json::array();
    out.push_back({{"downscale", cfg.info_gain.downscale}, {"pixels", ig.pixels()}, {"floor_size", main_floor}});
    std::vector<Pose> poses;
    for (const auto& [k, c] : pool.candidates()) poses.push_back(c.T_W_C);
    for (int f : cfg.compare_ig_downscales) {
      InfoGainConfig ic = cfg.info_gain;
      ic.downscale = f;
      const InfoGain other(camera, ic);
      const std::vector<int> un = other.uncoveredPixels(mapper.map(), poses);
      const auto [floor, best] = floorOf(geometricGain(std::vector<double>(un.begin(), un.end()), positions, here));
      out.push_back({{"downscale", f}, {"pixels", other.pixels()}, {"floor_size", floor}, {"same_best", best == main_best}});
    }
    return out;
  }
  std::string planningSceneLine(int t, const std::vector<Candidate>& cands, const std::vector<std::uint64_t>& keys,
                                const Selection& sel, const ObjectMemory* mem) const;
  void dumpPlanning(int t, const std::vector<Candidate>& cands, const std::vector<std::uint64_t>& keys,
                    const Selection& sel, const ObjectMemory* mem) const;
  void writeObjects() const;
  void snapshot(int budget);
  void writeTrajectory() const;
  void writeMetrics(bool complete) const;
  void writeFinal() const;
};

void Episode::State::planStep(int t, const Frame& latest) {
  nlohmann::json log;
  log["frame"] = t;
  if (detector) {
    // eq. 3: detect on the latest frame when the schedule says so; otherwise the memory is
    // carried over.
    const auto t_det = Clock::now();
    if (detectionDue(t, true)) log["detection"] = detectOn(latest, t);
    if (!path_detections.empty()) {
      nlohmann::json a = nlohmann::json::array();
      for (const auto& d : path_detections) a.push_back(nlohmann::json::parse(d));
      log["path_detections"] = a;
      path_detections.clear();
    }
    log["objects"] = memory.objects().size();
    const double dt = since(t_det);
    times.selection += dt;
    times.detection += dt;
    times.planning += dt;
  }
  const auto t_pool = Clock::now();
  std::size_t added = pool.update(grid);
  times.candidates += since(t_pool);
  std::vector<std::uint64_t> keys;
  std::vector<double> igs;
  std::vector<Vec3d> positions;
  int unreachable = 0;
  std::string status = "dry";
  // Score the pool, prune it, move through the stages until a target is planned or none is left.
  while (true) {
    const auto t_ig = Clock::now();
    std::vector<Pose> poses;
    for (const auto& [k, c] : pool.candidates()) poses.push_back(c.T_W_C);
    const std::vector<int> un = ig.uncoveredPixels(mapper.map(), poses);
    std::size_t i = 0;
    for (auto& [k, c] : pool.candidates()) c.ig = un[i++];
    pool.prune(ig.pixels());
    times.info_gain += since(t_ig);
    if (pool.empty()) {
      if (pool.advanceStage()) {
        const auto t_stage = Clock::now();
        added += pool.update(grid);
        times.candidates += since(t_stage);
        continue;
      }
      break;
    }
    keys.clear();
    igs.clear();
    positions.clear();
    for (const auto& [k, c] : pool.candidates()) {
      keys.push_back(k);
      igs.push_back(c.ig);
      positions.push_back(c.T_W_C.translation().cast<double>());
    }
    const auto t_plan = Clock::now();
    const Vec3d here = current.translation().cast<double>();
    if (!cfg.compare_ig_downscales.empty()) log["ig_resolution"] = compareIgResolutions(igs, positions, here);
    bool planned = false, start_blocked = false;
    while (!keys.empty()) {
      const std::vector<double> geo = geometricGain(igs, positions, here);
      std::vector<Candidate> cands(keys.size());
      for (std::size_t j = 0; j < keys.size(); ++j) cands[j] = {pool.candidates().at(keys[j]).T_W_C, geo[j], keys[j]};
      const ObjectMemory* mem = detector ? &localisation->selectionMemory(memory, grid) : nullptr;
      const SelectionContext ctx{grid, camera, mem, current, t};
      const auto t_sel = Clock::now();
      const Selection sel = selector->select(ctx, cands);
      times.selection += since(t_sel);
      if (!cfg.dump_planning_dir.empty()) dumpPlanning(t, cands, keys, sel, mem);
      const std::uint64_t key = keys[sel.index];
      const PoolCandidate target = pool.candidates().at(key);
      const PlanResult r = planner->plan(here, target.T_W_C.translation().cast<double>());
      if (r.status == PlanStatus::kStartBlocked) {
        start_blocked = true;
        break;
      }
      pool.erase(key);
      if (!r.ok()) {
        ++unreachable;
        keys.erase(keys.begin() + static_cast<long>(sel.index));
        igs.erase(igs.begin() + static_cast<long>(sel.index));
        positions.erase(positions.begin() + static_cast<long>(sel.index));
        continue;
      }
      const auto path = smoothTrajectory(r.path_W, Eigen::Quaterniond(current.linear().cast<double>()),
                                         Eigen::Quaterniond(target.T_W_C.linear().cast<double>()), cfg.smoother);
      queue.assign(path.begin(), path.end());
      // The log: the pool as scored, the top of IG_geo, the choice.
      std::vector<std::size_t> order(cands.size());
      for (std::size_t j = 0; j < order.size(); ++j) order[j] = j;
      const std::size_t top = std::min<std::size_t>(5, order.size());
      std::partial_sort(order.begin(), order.begin() + static_cast<long>(top), order.end(), [&](std::size_t a, std::size_t b) {
        return cands[a].geo_gain > cands[b].geo_gain || (cands[a].geo_gain == cands[b].geo_gain && a < b);
      });
      nlohmann::json topj = nlohmann::json::array();
      for (std::size_t j = 0; j < top; ++j) {
        nlohmann::json e = {{"key", keys[order[j]]}, {"ig_geo", cands[order[j]].geo_gain}, {"ig", igs[order[j]]}};
        if (!sel.candidate_ac.empty() && !std::isnan(sel.candidate_ac[order[j]])) e["ac"] = sel.candidate_ac[order[j]];
        topj.push_back(e);
      }
      const Vec3f p = target.T_W_C.translation();
      const Vec3f dir = target.T_W_C.linear().col(2);
      log["chosen"] = {{"key", key}, {"voxel", {target.voxel.x, target.voxel.y, target.voxel.z}}, {"view", target.view},
                       {"stage", target.stage}, {"position", {p.x(), p.y(), p.z()}}, {"direction", {dir.x(), dir.y(), dir.z()}},
                       {"ig", target.ig}, {"ig_geo", cands[sel.index].geo_gain}, {"reason", toString(sel.reason)}};
      nlohmann::json sc = nlohmann::json::object();
      for (const auto& [name, value] : sel.scores) sc[name] = value;
      log["selection"] = sc;
      if (!sel.note.empty()) log["fallback"] = sel.note;
      log["changed_choice"] = sel.index != argmaxGeoGain(cands);
      log["geometric_choice_key"] = keys[argmaxGeoGain(cands)];
      log["top_ig_geo"] = topj;
      log["path_length_m"] = r.length_m();
      log["path_frames"] = path.size();
      log["rrt_iterations"] = r.iterations;
      planning_scene.push_back(planningSceneLine(t, cands, keys, sel, mem));
      targets.emplace_back(p, dir);
      status = "planned";
      planned = true;
      break;
    }
    times.planning += since(t_plan);
    if (planned) break;
    if (start_blocked) {
      status = "start_blocked";
      break;
    }
    // Every candidate was unreachable: the pool is empty now; the next pass moves on a stage.
  }
  ++planning_steps;
  log["stage"] = pool.stage();
  log["pool_added"] = added;
  log["pool_size"] = pool.size() + (status == "planned" ? 1 : 0);  // as scored, the chosen one included
  log["unreachable_dropped"] = unreachable;
  if (status == "planned") look_arounds = 0;
  if (status == "dry" && look_arounds < cfg.look_around_turns) {
    // Deviation (reliability): an empty pool right after arriving somewhere (typically frame 0,
    // which may see no lattice voxel in free space) is not the end of exploration. Turn in place by
    // look_around_deg about the world z axis, one max_rotation step a frame, then plan again; only
    // when look_around_turns such turns in a row found nothing is the pool really dry.
    ++look_arounds;
    const int steps = std::max(1, static_cast<int>(std::ceil(cfg.look_around_deg / cfg.smoother.max_rotation_deg - 1e-9)));
    const double step_rad = cfg.look_around_deg / steps * 3.14159265358979323846 / 180.0;
    for (int k = 1; k <= steps; ++k) {
      Pose p = current;
      p.linear() = (Eigen::AngleAxisf(static_cast<float>(k * step_rad), Vec3f::UnitZ()) * current.linear()).eval();
      queue.push_back(p);
    }
    status = "look_around";
    log["look_around_frames"] = steps;
  }
  log["status"] = status;
  if (status != "planned" && status != "look_around") {
    // docs/backbone.md §4: the pool ran dry before the budget: stay and refine on stored keyframes.
    dry = status == "dry";
    const auto t_ref = Clock::now();
    if (dry && cfg.post_refine_iterations > 0 && !mapper.keyframes().empty()) mapper.refine(cfg.post_refine_iterations);
    times.mapping += since(t_ref);
    log["post_refine_iterations"] = dry ? cfg.post_refine_iterations : 0;
  }
  planning_log.push_back(log.dump());
}

void Episode::State::writeTrajectory() const {
  std::vector<StampedPose> out;
  for (std::size_t i = 0; i < trajectory.size(); ++i) out.push_back({static_cast<double>(i), trajectory[i]});
  writeTumTrajectory(path("trajectory.txt"), out);
  std::string lines;
  for (const auto& l : planning_log) lines += l + "\n";
  writeFileAtomically(path("planning.jsonl"), lines);
  lines.clear();
  for (const auto& l : planning_scene) lines += l + "\n";
  writeFileAtomically(path("planning_scene.jsonl"), lines);
}

std::string metricsJson(const std::string& scene, const std::string& method, std::uint64_t seed,
                        const std::vector<BudgetResult>& budgets, bool complete) {
  nlohmann::json j;
  j["scene"] = scene;
  j["method"] = method;
  j["seed"] = seed;
  j["complete"] = complete;
  j["budgets"] = nlohmann::json::array();
  for (const auto& b : budgets) {
    nlohmann::json e;
    e["budget"] = b.budget;
    e["frames"] = b.frames;
    e["travelled_m"] = b.travelled_m;
    e["turned_deg"] = b.turned_deg;
    e["planning_steps"] = b.planning_steps;
    e["gaussians"] = b.metrics.gaussians;
    e["recon_points"] = b.metrics.recon_points;
    e["observable"] = pointJson(b.metrics.observable, true);
    e["all"] = pointJson(b.metrics.all, true);
    e["object_observable"] = pointJson(b.metrics.objects_observable, false);
    e["object_all"] = pointJson(b.metrics.objects_all, false);
    nlohmann::json cls = nlohmann::json::object();
    for (const auto& [name, m] : b.metrics.objects_by_class) cls[name] = pointJson(m, false);
    e["object_observable_by_class"] = cls;
    e["render"] = {{"views", b.metrics.render_views}, {"psnr_db", b.metrics.psnr_db}, {"ssim", b.metrics.ssim},
                   {"depth_l1_cm", b.metrics.depth_l1_cm}};
    j["budgets"].push_back(e);
  }
  return j.dump(2) + "\n";
}

void Episode::State::writeMetrics(bool complete) const {
  writeFileAtomically(path("metrics.json"), metricsJson(scene.name, method, cfg.seed, result.budgets, complete));
  nlohmann::json tj;
  tj["render_s"] = times.render;
  tj["occupancy_s"] = times.occupancy;
  tj["mapping_s"] = times.mapping;
  tj["candidates_s"] = times.candidates;
  tj["info_gain_s"] = times.info_gain;
  tj["planning_s"] = times.planning;
  tj["selection_s"] = times.selection;
  tj["detection_s"] = times.detection;
  tj["detector_s"] = times.detector;
  tj["select_proxies_s"] = select_profile.proxies_s;
  tj["select_bounds_s"] = select_profile.bounds_s;
  tj["select_exact_s"] = select_profile.exact_s;
  tj["evaluation_s"] = times.evaluation;
  tj["output_s"] = times.output;
  tj["setup_s"] = times.setup;
  tj["total_s"] = times.total();
  tj["threads"] = cfg.num_threads > 0 ? cfg.num_threads : omp_get_max_threads();
  writeFileAtomically(path("timings.json"), tj.dump(2) + "\n");
}

void Episode::State::snapshot(int budget) {
  const auto t0 = Clock::now();
  BudgetResult b;
  b.budget = budget;
  b.frames = static_cast<int>(trajectory.size());
  b.travelled_m = travelled_m;
  b.turned_deg = turned_deg;
  b.planning_steps = planning_steps;
  CoverageLabels labels;
  b.metrics = evaluator->evaluate(mapper.map(), cfg.save_labels ? &labels : nullptr);
  times.evaluation += since(t0);
  result.budgets.push_back(b);
  if (!writing()) return;
  const auto t1 = Clock::now();
  const std::string tag = "_f" + std::to_string(budget);
  if (cfg.save_maps) saveGaussianPly(mapper.map(), path("map" + tag + ".ply"));
  if (cfg.save_labels) writeCoverageLabels(path("coverage" + tag + ".ply"), *evaluator, labels);
  writeTrajectory();
  times.output += since(t1);
  writeMetrics(false);
}

void Episode::State::writeFinal() const {
  // Occupancy at the end: a slice at the start height and a top-down summary.
  writePng8(path("occupancy_slice.png"), grid.sliceImage(scene.start_T_W_C.translation().z()));
  writePng8(path("occupancy_top.png"), grid.topDownImage());
  auto cloud = [](const std::vector<std::pair<Vec3f, Vec3f>>& pts, const std::vector<double>& extra,
                  const char* extra_name) {
    PlyData ply;
    PlyElement v;
    v.name = "vertex";
    v.count = pts.size();
    for (const char* n : {"x", "y", "z", "nx", "ny", "nz"}) v.properties.push_back(PlyProperty{n, PlyType::kFloat32, false, PlyType::kUint8, {}, {}});
    v.properties.push_back(PlyProperty{extra_name, PlyType::kFloat32, false, PlyType::kUint8, {}, {}});
    for (std::size_t i = 0; i < pts.size(); ++i) {
      for (int a = 0; a < 3; ++a) v.properties[static_cast<std::size_t>(a)].values.push_back(pts[i].first[a]);
      for (int a = 0; a < 3; ++a) v.properties[static_cast<std::size_t>(3 + a)].values.push_back(pts[i].second[a]);
      v.properties[6].values.push_back(extra[i]);
    }
    ply.elements.push_back(std::move(v));
    return ply;
  };
  std::vector<std::pair<Vec3f, Vec3f>> tp;
  std::vector<double> ti;
  for (std::size_t i = 0; i < trajectory.size(); ++i) {
    tp.emplace_back(trajectory[i].translation(), trajectory[i].linear().col(2));
    ti.push_back(static_cast<double>(i));
  }
  writePly(path("trajectory.ply"), cloud(tp, ti, "frame"));
  std::vector<std::pair<Vec3f, Vec3f>> cp;
  std::vector<double> ci;
  for (const auto& [k, c] : pool.candidates()) {
    cp.emplace_back(c.T_W_C.translation(), c.T_W_C.linear().col(2));
    ci.push_back(c.ig);
  }
  writePly(path("candidates.ply"), cloud(cp, ci, "ig"));
  std::vector<double> order;
  for (std::size_t i = 0; i < targets.size(); ++i) order.push_back(static_cast<double>(i));
  writePly(path("targets.ply"), cloud(targets, order, "step"));
  if (detector) writeObjects();
}

nlohmann::json memoryJson(const ObjectMemory& m) {
  nlohmann::json a = nlohmann::json::array();
  for (const auto& o : m.objects()) {
    a.push_back({{"label", o.label}, {"weight", o.weight}, {"centroid", {o.centroid_W.x(), o.centroid_W.y(), o.centroid_W.z()}},
                 {"extent_min", {o.extent_min_W.x(), o.extent_min_W.y(), o.extent_min_W.z()}},
                 {"extent_max", {o.extent_max_W.x(), o.extent_max_W.y(), o.extent_max_W.z()}},
                 {"points", o.points}, {"observations", o.observations}, {"instances", o.instances}});
  }
  return a;
}

void Episode::State::writeObjects() const {
  const ObjectMemory& sel_mem = localisation->lastSelectionMemory(memory);
  nlohmann::json j;
  j["detections_run"] = detections_run;
  j["objects"] = memoryJson(memory);
  if (&sel_mem != &memory) j["selection_objects"] = memoryJson(sel_mem);
  j["proxy_variant"] = cfg.proxy_variant;
  writeFileAtomically(path("objects.json"), j.dump(2) + "\n");
  // Proxies (final grid) as points and the object boxes as edges, for 3D viewers.
  const auto proxies = extractProxies(sel_mem, grid, cfg.occamview.proxy);
  PlyData ply;
  PlyElement v;
  v.name = "vertex";
  for (const char* n : {"x", "y", "z"}) v.properties.push_back(PlyProperty{n, PlyType::kFloat32, false, PlyType::kUint8, {}, {}});
  v.properties.push_back(PlyProperty{"object", PlyType::kInt32, false, PlyType::kUint8, {}, {}});
  v.properties.push_back(PlyProperty{"kind", PlyType::kUint8, false, PlyType::kUint8, {}, {}});  // 0 proxy voxel, 1 box corner
  auto addPoint = [&](const Vec3d& p, int object, int kind) {
    for (int a = 0; a < 3; ++a) v.properties[static_cast<std::size_t>(a)].values.push_back(p[a]);
    v.properties[3].values.push_back(object);
    v.properties[4].values.push_back(kind);
    ++v.count;
  };
  for (const auto& p : proxies)
    for (const auto& c : p.centers_W) addPoint(c, p.object, 0);
  PlyElement e;
  e.name = "edge";
  e.properties.push_back(PlyProperty{"vertex1", PlyType::kInt32, false, PlyType::kUint8, {}, {}});
  e.properties.push_back(PlyProperty{"vertex2", PlyType::kInt32, false, PlyType::kUint8, {}, {}});
  for (std::size_t oi = 0; oi < sel_mem.objects().size(); ++oi) {
    const auto& o = sel_mem.objects()[oi];
    const std::size_t base = v.count;
    for (int k = 0; k < 8; ++k) {
      addPoint(Vec3d(k & 1 ? o.extent_max_W.x() : o.extent_min_W.x(), k & 2 ? o.extent_max_W.y() : o.extent_min_W.y(),
                     k & 4 ? o.extent_max_W.z() : o.extent_min_W.z()),
               static_cast<int>(oi), 1);
    }
    for (int a = 0; a < 8; ++a)
      for (int b = a + 1; b < 8; ++b) {
        const int diff = a ^ b;
        if (diff != 1 && diff != 2 && diff != 4) continue;
        e.properties[0].values.push_back(static_cast<double>(base + static_cast<std::size_t>(a)));
        e.properties[1].values.push_back(static_cast<double>(base + static_cast<std::size_t>(b)));
        ++e.count;
      }
  }
  ply.elements.push_back(std::move(v));
  ply.elements.push_back(std::move(e));
  writePly(path("proxies.ply"), ply);
  // Figure: the occupancy slice at the start height, proxy voxels (any height) magenta, centroids yellow.
  const int ppv = 4;
  ImageRgb8 img = grid.sliceImage(scene.start_T_W_C.translation().z(), ppv);
  auto paint = [&](const Vec3d& p, std::array<std::uint8_t, 3> rgb, int r) {
    const VoxelIndex vi = grid.voxelAt(p);
    const int px = vi.x * ppv + ppv / 2, py = (grid.dims().y() - 1 - vi.y) * ppv + ppv / 2;
    for (int dy = -r; dy <= r; ++dy)
      for (int dx = -r; dx <= r; ++dx) {
        const int x = px + dx, y = py + dy;
        if (x < 0 || y < 0 || x >= img.width() || y >= img.height()) continue;
        for (int c = 0; c < 3; ++c) img.at(x, y, c) = rgb[static_cast<std::size_t>(c)];
      }
  };
  for (const auto& p : proxies)
    for (const auto& c : p.centers_W) paint(c, {220, 0, 220}, 1);
  for (const auto& o : sel_mem.objects()) paint(o.centroid_W, {255, 230, 0}, 3);
  writePng8(path("occupancy_proxies.png"), img);
}

// One line of planning_scene.jsonl (docs/formats.md): the scored pool with poses, IG_geo and AC,
// the floor set, both choices, the selection memory's boxes and its proxy voxels, as the planned
// selection of planning step `planning_steps` saw them. Read by `occamview view`.
std::string Episode::State::planningSceneLine(int t, const std::vector<Candidate>& cands,
                                              const std::vector<std::uint64_t>& keys, const Selection& sel,
                                              const ObjectMemory* mem) const {
  nlohmann::json j;
  j["step"] = planning_steps;
  j["frame"] = t;
  nlohmann::json cj = nlohmann::json::array();
  for (std::size_t i = 0; i < cands.size(); ++i) {
    const bool has_ac = i < sel.candidate_ac.size() && !std::isnan(sel.candidate_ac[i]);
    cj.push_back({{"key", keys[i]}, {"pose_tum", formatPoseTum(cands[i].T_W_C)}, {"ig_geo", cands[i].geo_gain},
                  {"ac", has_ac ? nlohmann::json(sel.candidate_ac[i]) : nlohmann::json(nullptr)}});
  }
  j["candidates"] = cj;
  j["floor"] = sel.floor_set;
  j["chosen"] = sel.index;
  j["geometric_choice"] = argmaxGeoGain(cands);
  nlohmann::json oj = nlohmann::json::array();
  nlohmann::json pj = nlohmann::json::array();
  if (mem) {
    for (const auto& o : mem->objects()) {
      oj.push_back({{"label", o.label}, {"weight", o.weight},
                    {"extent_min", {o.extent_min_W.x(), o.extent_min_W.y(), o.extent_min_W.z()}},
                    {"extent_max", {o.extent_max_W.x(), o.extent_max_W.y(), o.extent_max_W.z()}}});
    }
    for (const auto& p : extractProxies(*mem, grid, cfg.occamview.proxy)) {
      std::vector<std::size_t> lin;
      lin.reserve(p.voxels.size());
      for (const auto& v : p.voxels) lin.push_back(grid.linear(v));
      pj.push_back({{"object", p.object}, {"voxels", lin}});
    }
  }
  j["objects"] = oj;
  j["proxies"] = pj;
  j["grid"] = {{"dims", {grid.dims().x(), grid.dims().y(), grid.dims().z()}},
               {"origin", {grid.origin_W().x(), grid.origin_W().y(), grid.origin_W().z()}},
               {"voxel_size", grid.voxelSize()}};
  // The grid's horizontal layer at the chosen view's height, run-length encoded over x fastest,
  // then y: the occupancy a top-down figure of the step draws.
  const int layer = std::clamp(grid.voxelAt(Vec3f(cands[sel.index].T_W_C.translation())).z, 0, grid.dims().z() - 1);
  nlohmann::json rle = nlohmann::json::array();
  int prev = -1, run = 0;
  for (int y = 0; y < grid.dims().y(); ++y) {
    for (int x = 0; x < grid.dims().x(); ++x) {
      const int st = static_cast<int>(grid.state({x, y, layer}));
      if (st == prev) {
        ++run;
        continue;
      }
      if (run > 0) rle.push_back({prev, run});
      prev = st;
      run = 1;
    }
  }
  if (run > 0) rle.push_back({prev, run});
  j["slice"] = {{"z_index", layer}, {"z_m", grid.origin_W().z() + (layer + 0.5) * grid.voxelSize()},
                {"states", "0 unknown, 1 free, 2 free-near-surface, 3 occupied"}, {"states_rle", rle}};
  return j.dump();
}

void Episode::State::dumpPlanning(int t, const std::vector<Candidate>& cands, const std::vector<std::uint64_t>& keys,
                                  const Selection& sel, const ObjectMemory* mem) const {
  nlohmann::json j;
  j["schema"] = "occamview-planning-dump/1";
  j["frame"] = t;
  j["camera"] = {{"width", camera.width}, {"height", camera.height}, {"fx", camera.fx}, {"fy", camera.fy}, {"cx", camera.cx}, {"cy", camera.cy}};
  j["method"] = method;
  j["config"] = nlohmann::json::parse(episodeConfigJson(cfg))["occamview"];
  nlohmann::json cj = nlohmann::json::array();
  for (std::size_t i = 0; i < cands.size(); ++i) cj.push_back({{"key", keys[i]}, {"pose_tum", formatPoseTum(cands[i].T_W_C)}, {"ig_geo", cands[i].geo_gain}});
  j["candidates"] = cj;
  j["objects"] = mem ? memoryJson(*mem) : nlohmann::json::array();
  nlohmann::json pj = nlohmann::json::array();
  if (mem) {
    for (const auto& p : extractProxies(*mem, grid, cfg.occamview.proxy)) {
      std::vector<std::size_t> lin;
      for (const auto& v : p.voxels) lin.push_back(grid.linear(v));
      pj.push_back({{"object", p.object}, {"weight", p.weight}, {"voxels", lin}});
    }
  }
  j["proxies"] = pj;
  // Grid states run-length encoded over the linear order (x fastest, then y, then z).
  nlohmann::json rle = nlohmann::json::array();
  const auto& raw = grid.raw();
  for (std::size_t i = 0; i < raw.size();) {
    std::size_t k = i;
    while (k < raw.size() && raw[k] == raw[i]) ++k;
    rle.push_back({raw[i], k - i});
    i = k;
  }
  j["grid"] = {{"dims", {grid.dims().x(), grid.dims().y(), grid.dims().z()}},
               {"origin", {grid.origin_W().x(), grid.origin_W().y(), grid.origin_W().z()}},
               {"voxel_size", grid.voxelSize()}, {"states", "0 unknown, 1 free, 2 free-near-surface, 3 occupied"},
               {"states_rle", rle}};
  nlohmann::json acj = nlohmann::json::array();  // null where pruning left AC uncomputed
  for (double v : sel.candidate_ac) acj.push_back(std::isnan(v) ? nlohmann::json(nullptr) : nlohmann::json(v));
  j["ac"] = acj;
  j["floor"] = sel.floor_set;
  j["chosen"] = sel.index;
  j["geometric_choice"] = argmaxGeoGain(cands);
  j["reason"] = toString(sel.reason);
  j["fallback"] = sel.note;
  std::filesystem::create_directories(cfg.dump_planning_dir);
  char name[64];
  std::snprintf(name, sizeof name, "step_f%04d_%02zu.json", t, dump_counter++);
  writeFileAtomically((std::filesystem::path(cfg.dump_planning_dir) / name).string(), j.dump() + "\n");
}

Episode::Episode(const Scene& scene, EpisodeConfig config, std::string out_dir, std::string scene_dir)
    : s_(std::make_unique<State>(scene, std::move(config), std::move(out_dir), std::move(scene_dir), nullptr)) {}

Episode::Episode(const Scene& scene, EpisodeConfig config, std::string out_dir, std::string scene_dir,
                 std::unique_ptr<ViewSelector> selector)
    : s_(std::make_unique<State>(scene, std::move(config), std::move(out_dir), std::move(scene_dir),
                                 selector ? std::move(selector) : throw ConfigError("Episode: the selector is null"))) {}

Episode::~Episode() = default;

void Episode::setFrameObserver(std::function<void(const Frame&)> observer) { s_->frame_observer = std::move(observer); }
const EpisodeConfig& Episode::config() const { return s_->cfg; }
const PinholeCamera& Episode::camera() const { return s_->camera; }
const OccupancyGrid& Episode::grid() const { return s_->grid; }
const GaussianMap& Episode::map() const { return s_->mapper.map(); }
const ObjectMemory* Episode::objectMemory() const { return s_->detector ? &s_->memory : nullptr; }
const std::vector<Pose>& Episode::trajectory() const { return s_->trajectory; }
const std::vector<BudgetResult>& Episode::budgets() const { return s_->result.budgets; }
const std::string& Episode::method() const { return s_->method; }

EpisodeResult Episode::run(const std::atomic<bool>* stop, const std::function<void(const EpisodeProgress&)>& progress) {
  State& s = *s_;
  const auto t_start = Clock::now();
  // The evaluator first: a scene it cannot sample (no area) fails before any file is written.
  s.evaluator = std::make_unique<Evaluator>(s.scene, s.sim, s.cfg.eval);
  if (s.writing()) {
    std::filesystem::create_directories(s.out_dir);
    nlohmann::json j;
    j["config"] = nlohmann::json::parse(episodeConfigJson(s.cfg));
    j["git_revision"] = gitRevision();
    j["scene"] = {{"name", s.scene.name}, {"source", s.scene.source}, {"licence", s.scene.licence}, {"dir", s.scene_dir}};
    j["start_pose_tum"] = formatPoseTum(s.scene.start_T_W_C);
    if (s.external_selector) j["selector"] = s.method;
    writeFileAtomically(s.path("config.json"), j.dump(2) + "\n");
  }
  s.times.setup += since(t_start);

  std::vector<int> budgets = s.cfg.budgets;
  std::sort(budgets.begin(), budgets.end());
  const int max_frames = budgets.back();
  s.current = s.scene.start_T_W_C;
  EpisodeProgress prog;
  prog.max_frames = max_frames;
  for (int t = 0; t < max_frames; ++t) {
    if (stop && stop->load()) {
      s.result.interrupted = true;
      break;
    }
    const bool planning = s.queue.empty();
    if (!planning) {
      const Pose next = s.queue.front();
      s.queue.pop_front();
      s.travelled_m += (next.translation() - s.current.translation()).cast<double>().norm();
      const Eigen::AngleAxisd aa(Eigen::Matrix3d(s.current.linear().cast<double>().transpose() * next.linear().cast<double>()));
      s.turned_deg += std::abs(aa.angle()) * 180.0 / 3.14159265358979323846;
      s.current = next;
    }
    auto t0 = Clock::now();
    const Frame f = s.sim.render(s.current);
    s.times.render += since(t0);
    s.trajectory.push_back(s.current);
    if (s.frame_observer) s.frame_observer(f);
    if (t == 0 || (t + 1) % s.cfg.mapping_every == 0 || planning) {
      t0 = Clock::now();
      integrateDepth(s.grid, f.depth, f.camera, f.T_W_C);
      s.times.occupancy += since(t0);
      t0 = Clock::now();
      s.mapper.update(f, t);
      s.times.mapping += since(t0);
      if (planning) s.times.planning_frame_mapping += since(t0);
    }
    if (t % s.cfg.keyframe_every == 0 && (t == 0 || !planning)) s.mapper.addKeyframe(f, t);
    if (std::binary_search(budgets.begin(), budgets.end(), t + 1)) {
      s.snapshot(t + 1);
      prog.last_budget = t + 1;
    }
    ++s.frames_since_detection;
    if (!planning && s.detectionDue(t, false)) {
      const auto t_det = Clock::now();
      s.path_detections.push_back(s.detectOn(f, t).dump());
      const double dt = since(t_det);
      s.times.planning += dt;
      s.times.selection += dt;
      s.times.detection += dt;
    }
    if (planning && t + 1 < max_frames) s.planStep(t, f);
    s.result.frames = t + 1;
    if (progress) {
      prog.frame = t + 1;
      prog.elapsed_s = since(t_start);
      prog.pool = s.pool.size();
      prog.gaussians = s.mapper.map().size();
      prog.stage = s.pool.stage();
      progress(prog);
    }
  }
  if (s.writing()) {
    const auto t1 = Clock::now();
    s.writeTrajectory();
    s.writeFinal();
    s.times.output += since(t1);
    s.writeMetrics(!s.result.interrupted);
  }
  s.times.planning_steps = s.planning_steps;
  s.syncSelectionProfile();
  s.result.times = s.times;
  return s.result;
}

}  // namespace occamview
