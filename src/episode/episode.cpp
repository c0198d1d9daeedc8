#include "occamview/episode/episode.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <deque>
#include <filesystem>
#include <iostream>
#include <nlohmann/json.hpp>
#include <optional>
#include <set>

#include "occamview/core/angles.h"
#include "occamview/core/error.h"
#include "occamview/core/file_io.h"
#include "occamview/core/scope_timer.h"
#include "occamview/core/threads.h"
#include "occamview/core/trajectory_io.h"
#include "occamview/episode/output_dir.h"
#include "occamview/objects/detector_registry.h"
#include "occamview/objects/onnx_detector.h"
#include "occamview/objects/proxy_localisation.h"
#include "occamview/occupancy/integrator.h"
#include "occamview/planning/planner_registry.h"
#include "occamview/planning/rrt_planner.h"
#include "occamview/planning/trajectory_smoother.h"
#include "occamview/selection/selector_registry.h"
#include "occamview/sim/simulator.h"
#include "run_outputs.h"

namespace occamview {

namespace {

using Clock = SteadyClock;
double since(Clock::time_point t0) { return secondsSince(t0); }

// Said once a process: a cache that cannot be written costs time, never a result.
void warnCacheUnwritable(const std::string& why) {
  static std::atomic<bool> said{false};
  if (!said.exchange(true)) {
    std::cerr << "occamview: warning: the evaluation cache is not written (" << why
              << "): every episode prepares the evaluation again (--cache-dir DIR, or --no-cache)\n";
  }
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
  return prepareOutputDir(dir, runOutputKind(), overwrite, "--overwrite (overwrite=True in Python)");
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
  const Frame big = [&] {
    const ScopeTimer timer(render_s);
    return sim.render(frame.T_W_C, detector_camera);
  }();
  std::vector<Detection> dets = detector.detect(big, frame_index);
  const float sx = static_cast<float>(frame.camera.width) / static_cast<float>(big.camera.width);
  const float sy = static_cast<float>(frame.camera.height) / static_cast<float>(big.camera.height);
  const int w = frame.camera.width, h = frame.camera.height;
  for (auto& d : dets) {
    d.x0 *= sx;
    d.x1 *= sx;
    d.y0 *= sy;
    d.y1 *= sy;
    if (d.mask.empty() || d.mask_width != big.camera.width || d.mask_height != big.camera.height) continue;
    // The mask at the sensor's size: each sensor pixel takes the detector pixel at its centre.
    std::vector<std::uint8_t> small(static_cast<std::size_t>(w) * static_cast<std::size_t>(h), 0);
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) {
        const int bx = std::min(d.mask_width - 1, static_cast<int>((x + 0.5f) / sx));
        const int by = std::min(d.mask_height - 1, static_cast<int>((y + 0.5f) / sy));
        small[static_cast<std::size_t>(y) * static_cast<std::size_t>(w) + static_cast<std::size_t>(x)] =
            d.mask[static_cast<std::size_t>(by) * static_cast<std::size_t>(d.mask_width) + static_cast<std::size_t>(bx)];
      }
    d.mask = std::move(small);
    d.mask_width = w;
    d.mask_height = h;
  }
  return dets;
}

std::unique_ptr<Detector> makeDetector(const EpisodeConfig& cfg, const Scene& scene, const std::string& image_dir) {
  DetectorSetup d = detectorSetup(cfg);
  for (const auto& o : scene.objects) {
    d.classes.push_back(o.class_name);
    // Not in the vocabulary Q (when one is given), or (detector.vocabulary coco) a class no COCO
    // detector can name: never detected, like structure.
    const bool queried =
        cfg.queries.empty() || std::find(cfg.queries.begin(), cfg.queries.end(), o.class_name) != cfg.queries.end();
    const bool nameable = cfg.detector_vocabulary != "coco" || cocoNameable(o.class_name);
    d.structural.push_back(o.structural || !queried || !nameable ? 1 : 0);
  }
  d.image_dir = image_dir;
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

/// The planning step in progress: its record, and the state of its choose–plan–retry loop over
/// the scored pool (keys, igs, positions shrink as chosen targets prove unreachable).
struct PlanStepState {
  PlanStepRecord rec;
  bool choosing = false;  // keys/igs/positions hold the pool of the current pass
  std::vector<std::uint64_t> keys;
  std::vector<double> igs;
  std::vector<Vec3d> positions;
  Vec3d here = Vec3d::Zero();
  std::vector<Candidate> cands;       // of the pending decision
  const ObjectMemory* mem = nullptr;  // what the selector read
  double plan_s = 0;                  // the pass's planning time so far, the caller's time left out
  Clock::time_point t_resume;
};

struct Episode::State {
  State(const Scene& sc, EpisodeConfig c, std::string out, std::string sdir, std::unique_ptr<ViewSelector> own,
        std::unique_ptr<FrameSource> frames = nullptr)
      : external_selector(own != nullptr),
        scene(sc),
        cfg(resolvedEpisodeConfig(sc, std::move(c))),
        out_dir(std::move(out)),
        scene_dir(std::move(sdir)),
        camera(frames ? frames->camera() : cfg.camera()),
        sim(sc, cfg.simulatorConfig()),
        detector_camera(frames ? frames->camera() : cfg.detectorCamera()),
        grid(sc.bounds_W, cfg.grid),
        mapper(camera, cfg.mapper),
        pool(cfg.candidates),
        ig(camera, cfg.info_gain),
        planner(makePlanner(cfg, grid)),
        selector(own ? std::move(own) : makeSelector(cfg)),
        method(external_selector ? selector->name() : cfg.method),
        memory(objectMemoryConfig(cfg)),
        source(std::move(frames)) {
    if (source) {
      // What needs the simulator's privileged images cannot run on recorded frames.
      if (selector->needsObjectMemory() && cfg.detector_type == "oracle") {
        throw ConfigError(
            "replay: detector.type oracle reads the simulator's instance image, which a recording has none of; "
            "use segments, yolov8, yolox, external or union");
      }
      if (cfg.detector_resolution != "sensor") {
        throw ConfigError("replay: detector.resolution '" + cfg.detector_resolution +
                          "' renders the view again at another size; a recording has only its own frames (use sensor)");
      }
      if (source->size() <= 0) throw ConfigError("replay: the recording has no frames");
    }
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
  std::function<void(const Frame&, int, const std::vector<Detection>&)> detection_observer;
  std::unique_ptr<Evaluator> evaluator;
  CacheOptions cache_options;
  ObjectMemory memory;
  std::unique_ptr<Detector> detector;               // null when the selector needs no object memory
  std::unique_ptr<ProxyLocalisation> localisation;  // with the detector: what the selector reads
  SelectionProfile select_profile;                  // the selector's select() parts
  std::vector<DetectionRecord> path_detections;     // detect_along_path runs since the last planning step
  mutable std::size_t dump_counter = 0;             // --dump-planning files written
  int frames_since_detection = 0;
  int detections_run = 0;

  Pose current = Pose::Identity();
  std::deque<Pose> queue;
  std::vector<Pose> trajectory;
  bool dry = false;
  int look_arounds = 0;  // look-around turns since the last planned path
  int planning_steps = 0;
  double travelled_m = 0, turned_deg = 0;
  /// Every planning step as its typed record; planning.jsonl is written from them (the recorder,
  /// writeTrajectory) only when the episode writes a run directory.
  std::vector<PlanStepRecord> plan_records;
  /// planning_scene.jsonl: what the viewer draws per planned step (the candidates, the floor, the
  /// objects and their proxies as they were then), made only when a run directory is written.
  std::vector<std::string> planning_scene;
  std::vector<std::pair<Vec3f, Vec3f>> targets;  // chosen candidates: position, view direction
  PhaseTimes times;
  EpisodeResult result;
  std::unique_ptr<FrameSource> source;      // a replay's frames (null: rendered by sim)
  std::unique_ptr<FrameExporter> exporter;  // --export-frames
  bool evaluate = true;                     // a scene without geometry has nothing to score against

  std::string path(const std::string& name) const { return (std::filesystem::path(out_dir) / name).string(); }
  bool writing() const { return !out_dir.empty(); }

  // The caller-driven loop (docs/episode.md, "Stepping an episode"). run() is start() and then
  // step(the suggestion) until done(); every frame and planning step goes through these.
  const std::atomic<bool>* stop = nullptr;
  std::function<void(const EpisodeProgress&)> progress;
  Clock::time_point t_start;
  std::vector<int> budgets;  // sorted
  int max_frames = 0;
  int frame_t = 0;  // the frame being processed
  bool started = false, finished = false;
  EpisodeProgress prog;
  std::optional<PlanStepState> step_state;
  bool deciding = false;  // a decision waits for step()
  Decision decision;
  SelectionDiagnostics no_diagnostics;  // of a choice that is not the selector's own

  /// Frames from t on, until a planning step asks for a decision or the episode ends (then the
  /// end-of-run files are written).
  void advance();
  /// After frame t (and its planning step): the frame count and the progress callback; t moves on.
  void endFrame();
  void finish();
  /// A planning step (docs/episode.md): detection on schedule, the pool updated and scored, then
  /// the selector's choice (a decision), or the look-around or the dry pool's refinement.
  void beginPlanStep(const Frame& latest);
  /// The choose–plan–retry loop: the next decision among the scored pool, or, when no stage has
  /// candidates left, the end of the step.
  void nextDecision();
  /// The chosen candidate planned to: kPlanned fills the record and the pose queue; an
  /// unreachable one leaves the pool and the next decision is asked.
  void resolve(std::size_t choice);
  /// The end of the choose–plan–retry pass: its planning time counted.
  void endPass();
  /// The rest of the step once its outcome is known: look-around, refinement, the log line.
  void endPlanStep();
  /// Scores the pool by IG (uncovered pixels) and prunes it, moving on a stage while it is empty.
  /// False when no stage has candidates left.
  bool scorePool(std::size_t& added);
  /// A dry pool right after arriving somewhere: turn in place (queued poses) instead of stopping.
  bool lookAround(PlanStepRecord& record);
  /// The schedule of eq. 3 (EpisodeConfig: detection_every, detect_first_frame,
  /// detect_along_path): is frame t, just rendered, a detection frame?
  bool detectionDue(int t, bool planning) const {
    if (!detector) return false;
    if (t == 0 && cfg.detect_first_frame) return true;
    if (!planning && !cfg.detect_along_path) return false;
    return frames_since_detection >= cfg.detection_every;
  }
  DetectionRecord detectOn(const Frame& f, int t) {
    // Boxes in the sensor frame, whose depth lifts them into the memory.
    const std::vector<Detection> dets = [&] {
      const ScopeTimer timer(&times.detector);
      return detectAtResolution(*detector, sim, f, detector_camera, t, &times.render);
    }();
    if (detection_observer) detection_observer(f, t, dets);
    const int used = memory.update(dets, f);
    frames_since_detection = 0;
    ++detections_run;
    return {t, dets.size(), used, detector->takeErrors()};
  }
  /// Analysis (info_gain.compare_downscales): the geo-floor of the pool at the episode's IG
  /// resolution and at each other one, for the same pool and map. Changes nothing.
  nlohmann::json compareIgResolutions(const std::vector<double>& igs, const std::vector<Vec3d>& positions,
                                      const Vec3d& here) const {
    // The selector's own floor rule (normalisation and τ of the config); the best = the argmax.
    auto floorOf = [&](const std::vector<double>& g) {
      const auto best = static_cast<std::size_t>(std::max_element(g.begin(), g.end()) - g.begin());
      return std::make_pair(static_cast<int>(geoFloor(normaliseScores(g, cfg.occamview.normalisation), cfg.occamview.tau).size()),
                            best);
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
  void dumpPlanning(const SelectionView& view) const;
  void snapshot(int budget);
  void writeTrajectory() const;
  void writeMetrics(bool complete) const;
  void writeFinal() const;
  void writeConfig() const;
  // One frame of the loop: the next pose of the queued path (with the distance and angle it
  // adds), the occupancy and map update of frame t, a detection on the path when one is due.
  void moveToNextPose();
  void moveTo(const Pose& next);
  void mapFrame(const Frame& f, int t, bool planning);
  void detectOnPath(const Frame& f, int t);
};

bool Episode::State::scorePool(std::size_t& added) {
  while (true) {
    {
      const ScopeTimer timer(&times.info_gain);
      std::vector<Pose> poses;
      for (const auto& [k, c] : pool.candidates()) poses.push_back(c.T_W_C);
      const std::vector<int> un = ig.uncoveredPixels(mapper.map(), poses);
      std::size_t i = 0;
      for (auto& [k, c] : pool.candidates()) c.ig = un[i++];
      pool.prune(ig.pixels());
    }
    if (!pool.empty()) return true;
    if (!pool.advanceStage()) return false;
    const ScopeTimer timer(&times.candidates);
    added += pool.update(grid);
  }
}

void Episode::State::nextDecision() {
  PlanStepState& st = *step_state;
  while (true) {
    if (!st.choosing) {
      // A new pass over the pool: scored (moving on a stage while one is empty), its arrays taken.
      if (!scorePool(st.rec.pool_added)) break;
      st.keys.clear();
      st.igs.clear();
      st.positions.clear();
      for (const auto& [k, c] : pool.candidates()) {
        st.keys.push_back(k);
        st.igs.push_back(c.ig);
        st.positions.push_back(c.T_W_C.translation().cast<double>());
      }
      st.t_resume = Clock::now();
      st.plan_s = 0;
      st.here = current.translation().cast<double>();
      if (!cfg.compare_ig_downscales.empty()) st.rec.ig_resolution = compareIgResolutions(st.igs, st.positions, st.here);
      st.choosing = true;
    }
    if (st.keys.empty()) {  // every candidate of the pass was unreachable: score the pool again
      endPass();
      continue;
    }
    const std::vector<double> geo = geometricGain(st.igs, st.positions, st.here);
    st.cands.assign(st.keys.size(), Candidate{});
    for (std::size_t j = 0; j < st.keys.size(); ++j) st.cands[j] = {pool.candidates().at(st.keys[j]).T_W_C, geo[j], st.keys[j]};
    st.mem = detector ? &localisation->selectionMemory(memory, grid) : nullptr;
    const SelectionContext ctx{grid, camera, st.mem, current, frame_t};
    {
      const ScopeTimer timer(&times.selection);
      decision.suggestion = selector->select(ctx, st.cands);
    }
    decision.frame = frame_t;
    decision.candidates = st.cands;
    st.plan_s += since(st.t_resume);  // the caller's time to decide is not the episode's
    deciding = true;
    return;
  }
  endPlanStep();  // dry: no stage has candidates left
}

void Episode::State::endPass() {
  PlanStepState& st = *step_state;
  st.plan_s += since(st.t_resume);
  times.planning += st.plan_s;
  st.choosing = false;
}

// Why this is longer than 80 lines: the planned outcome fills the record's every field from the
// pass's arrays; the parts that are not loop state (topByGeoGain, the writers) are outside.
void Episode::State::resolve(std::size_t choice) {
  PlanStepState& st = *step_state;
  st.t_resume = Clock::now();
  // The selector's own choice keeps its scores and diagnostics; another one (the caller's) is
  // recorded as external with its IG_geo, and the selector's diagnostics are not about it.
  const bool own = choice == decision.suggestion.index;
  Selection sel = decision.suggestion;
  if (!own) {
    sel = Selection{};
    sel.index = choice;
    sel.reason = SelectionReason::kExternal;
    sel.scores = {{"geo", st.cands[choice].geo_gain}};
  }
  const SelectionDiagnostics& diag = own ? selector->diagnostics() : no_diagnostics;
  const std::vector<Candidate>& cands = st.cands;
  const SelectionView view{frame_t, cands, st.keys, sel, diag, st.mem, grid, cfg.occamview.proxy};
  if (!cfg.dump_planning_dir.empty()) dumpPlanning(view);
  const std::uint64_t key = st.keys[sel.index];
  const PoolCandidate target = pool.candidates().at(key);
  const PlanResult r = planner->plan(st.here, target.T_W_C.translation().cast<double>());
  if (r.status == PlanStatus::kStartBlocked) {
    endPass();
    st.rec.status = "start_blocked";
    endPlanStep();
    return;
  }
  pool.erase(key);
  if (!r.ok()) {
    ++st.rec.unreachable_dropped;
    st.keys.erase(st.keys.begin() + static_cast<long>(sel.index));
    st.igs.erase(st.igs.begin() + static_cast<long>(sel.index));
    st.positions.erase(st.positions.begin() + static_cast<long>(sel.index));
    nextDecision();
    return;
  }
  const auto path = smoothTrajectory(r.path_W, Eigen::Quaterniond(current.linear().cast<double>()),
                                     Eigen::Quaterniond(target.T_W_C.linear().cast<double>()), cfg.smoother);
  queue.assign(path.begin(), path.end());
  const std::size_t geo_choice = argmaxGeoGain(cands);
  ChosenRecord c;
  c.target = target;
  c.ig_geo = cands[sel.index].geo_gain;
  c.reason = sel.reason;
  c.scores = sel.scores;
  c.fallback = sel.note;
  c.changed_choice = sel.index != geo_choice;
  c.geometric_choice_key = st.keys[geo_choice];
  c.top_ig_geo = topByGeoGain(cands, st.keys, st.igs, diag.candidate_ac);
  c.path_length_m = r.length_m();
  c.path_frames = path.size();
  c.rrt_iterations = r.iterations;
  if (st.mem) {
    for (const ObjectCredit& k : diag.chosen_credit) {
      const ObjectEntry& o = st.mem->objects().at(k.object);
      c.credit.push_back({k.object, o.label, o.instances, k.voxels, k.ac});
    }
  }
  st.rec.chosen = std::move(c);
  if (writing()) planning_scene.push_back(planningSceneLine(planning_steps, view));
  targets.emplace_back(target.T_W_C.translation(), target.T_W_C.linear().col(2));
  endPass();
  st.rec.status = "planned";
  endPlanStep();
}

bool Episode::State::lookAround(PlanStepRecord& record) {
  if (look_arounds >= cfg.look_around_turns) return false;
  // Deviation (reliability): an empty pool right after arriving somewhere (typically frame 0,
  // which may see no lattice voxel in free space) is not the end of exploration. Turn in place by
  // look_around_deg about the world z axis, one max_rotation step a frame, then plan again; only
  // when look_around_turns such turns in a row found nothing is the pool really dry.
  ++look_arounds;
  const int steps = std::max(1, static_cast<int>(std::ceil(cfg.look_around_deg / cfg.smoother.max_rotation_deg - 1e-9)));
  const double step_rad = degToRad(cfg.look_around_deg / steps);
  for (int k = 1; k <= steps; ++k) {
    Pose p = current;
    p.linear() = (Eigen::AngleAxisf(static_cast<float>(k * step_rad), Vec3f::UnitZ()) * current.linear()).eval();
    queue.push_back(p);
  }
  record.look_around_frames = steps;
  return true;
}

void Episode::State::beginPlanStep(const Frame& latest) {
  step_state.emplace();
  PlanStepRecord& rec = step_state->rec;
  rec.frame = frame_t;
  if (detector) {
    // eq. 3: detect on the latest frame when the schedule says so; otherwise the memory is
    // carried over.
    const ScopeTimer timer(&times.detection, &times.selection, &times.planning);
    if (detectionDue(frame_t, true)) rec.detection = detectOn(latest, frame_t);
    rec.path_detections = std::move(path_detections);
    path_detections.clear();
    rec.objects = memory.objects().size();
  }
  {
    const ScopeTimer timer(&times.candidates);
    rec.pool_added = pool.update(grid);
  }
  // Score the pool, choose, plan; when every candidate of a stage was unreachable, the pool is
  // empty and the next pass moves on a stage.
  rec.status = "dry";
  nextDecision();
}

void Episode::State::endPlanStep() {
  PlanStepRecord& rec = step_state->rec;
  ++planning_steps;
  rec.stage = pool.stage();
  rec.pool_size = pool.size() + (rec.status == "planned" ? 1 : 0);  // as scored, the chosen one included
  if (rec.status == "planned") look_arounds = 0;
  if (rec.status == "dry" && lookAround(rec)) rec.status = "look_around";
  if (rec.status != "planned" && rec.status != "look_around") {
    // docs/backbone.md §4: the pool ran dry before the budget: stay and refine on stored keyframes.
    dry = rec.status == "dry";
    const ScopeTimer timer(&times.mapping);
    if (dry && cfg.post_refine_iterations > 0 && !mapper.keyframes().empty()) mapper.refine(cfg.post_refine_iterations);
    rec.post_refine_iterations = dry ? cfg.post_refine_iterations : 0;
  }
  plan_records.push_back(std::move(rec));
  step_state.reset();
}

void Episode::State::writeTrajectory() const {
  std::vector<StampedPose> out;
  for (std::size_t i = 0; i < trajectory.size(); ++i) out.push_back({static_cast<double>(i), trajectory[i]});
  writeTumTrajectory(path("trajectory.txt"), out);
  std::string lines;
  for (const auto& r : plan_records) lines += planningLogLine(r) + "\n";
  writeFileAtomically(path("planning.jsonl"), lines);
  lines.clear();
  for (const auto& l : planning_scene) lines += l + "\n";
  writeFileAtomically(path("planning_scene.jsonl"), lines);
}

void Episode::State::writeMetrics(bool complete) const {
  writeFileAtomically(path("metrics.json"), metricsJson(scene.name, method, cfg.seed, result.budgets, complete));
  const int threads = resolveThreads(cfg.num_threads);
  writeFileAtomically(path("timings.json"), timingsJson(times, select_profile, threads, result.eval_cache));
}

void Episode::State::snapshot(int budget) {
  BudgetResult b;
  b.budget = budget;
  b.frames = static_cast<int>(trajectory.size());
  b.travelled_m = travelled_m;
  b.turned_deg = turned_deg;
  b.planning_steps = planning_steps;
  CoverageLabels labels;
  if (evaluator) {
    const ScopeTimer timer(&times.evaluation);
    b.metrics = evaluator->evaluate(mapper.map(), cfg.save_labels ? &labels : nullptr);
  } else {
    b.metrics.gaussians = mapper.map().size();
  }
  result.budgets.push_back(b);
  if (!writing()) return;
  {
    const ScopeTimer timer(&times.output);
    const std::string tag = "_f" + std::to_string(budget);
    if (cfg.save_maps) saveGaussianPly(mapper.map(), path("map" + tag + ".ply"));
    if (cfg.save_labels && evaluator) writeCoverageLabels(path("coverage" + tag + ".ply"), *evaluator, labels);
    writeTrajectory();
  }
  writeMetrics(false);
}

void Episode::State::writeFinal() const {
  writeEndOfRunFiles(out_dir, scene, grid, trajectory, pool, targets);
  if (detector) {
    writeObjectFiles(out_dir, scene, grid, memory, localisation->lastSelectionMemory(memory), detections_run, cfg.proxy_variant,
                     cfg.occamview.proxy);
  }
}

void Episode::State::dumpPlanning(const SelectionView& view) const {
  const nlohmann::json occamview_config = nlohmann::json::parse(episodeConfigJson(cfg))["occamview"];
  std::filesystem::create_directories(cfg.dump_planning_dir);
  char name[64];
  std::snprintf(name, sizeof name, "step_f%04d_%02zu.json", view.frame, dump_counter++);
  writeFileAtomically((std::filesystem::path(cfg.dump_planning_dir) / name).string(),
                      planningDumpJson(view, camera, method, occamview_config));
}

Episode::Episode(const Scene& scene, EpisodeConfig config, std::string out_dir, std::string scene_dir)
    : s_(std::make_unique<State>(scene, std::move(config), std::move(out_dir), std::move(scene_dir), nullptr)) {}

Episode::Episode(const Scene& scene, EpisodeConfig config, std::string out_dir, std::string scene_dir,
                 std::unique_ptr<ViewSelector> selector)
    : s_(std::make_unique<State>(scene, std::move(config), std::move(out_dir), std::move(scene_dir),
                                 selector ? std::move(selector) : throw ConfigError("Episode: the selector is null"))) {}

Episode::Episode(const Scene& scene, EpisodeConfig config, std::string out_dir, std::string scene_dir,
                 std::unique_ptr<FrameSource> frames)
    : s_(std::make_unique<State>(scene, std::move(config), std::move(out_dir), std::move(scene_dir), nullptr,
                                 frames ? std::move(frames) : throw ConfigError("Episode: the frame source is null"))) {
  s_->evaluate = !scene.mesh.triangles.empty();
}

Episode::~Episode() = default;

void Episode::setFrameExport(const std::string& dir) {
  if (s_->started) throw ConfigError("Episode::setFrameExport: the episode has started already");
  s_->exporter = std::make_unique<FrameExporter>(dir, s_->camera);
}

void Episode::setCache(CacheOptions options) {
  if (s_->started) throw ConfigError("Episode::setCache: the episode has started already");
  s_->cache_options = std::move(options);
}

void Episode::setFrameObserver(std::function<void(const Frame&)> observer) { s_->frame_observer = std::move(observer); }
void Episode::setDetectionObserver(std::function<void(const Frame&, int, const std::vector<Detection>&)> observer) {
  s_->detection_observer = std::move(observer);
}
const EpisodeConfig& Episode::config() const { return s_->cfg; }
const PinholeCamera& Episode::camera() const { return s_->camera; }
const OccupancyGrid& Episode::grid() const { return s_->grid; }
const GaussianMap& Episode::map() const { return s_->mapper.map(); }
const ObjectMemory* Episode::objectMemory() const { return s_->detector ? &s_->memory : nullptr; }
const std::vector<Pose>& Episode::trajectory() const { return s_->trajectory; }
const std::vector<BudgetResult>& Episode::budgets() const { return s_->result.budgets; }
const std::string& Episode::method() const { return s_->method; }

void Episode::State::writeConfig() const {
  nlohmann::json j;
  j["config"] = nlohmann::json::parse(episodeConfigJson(cfg));
  j["git_revision"] = gitRevision();
  j["scene"] = {{"name", scene.name}, {"source", scene.source}, {"licence", scene.licence}, {"dir", scene_dir}};
  j["start_pose_tum"] = formatPoseTum(scene.start_T_W_C);
  if (external_selector) j["selector"] = method;
  writeFileAtomically(path("config.json"), j.dump(2) + "\n");
}

void Episode::State::moveToNextPose() {
  const Pose next = queue.front();
  queue.pop_front();
  moveTo(next);
}

void Episode::State::moveTo(const Pose& next) {
  travelled_m += (next.translation() - current.translation()).cast<double>().norm();
  const Eigen::AngleAxisd aa(Eigen::Matrix3d(current.linear().cast<double>().transpose() * next.linear().cast<double>()));
  turned_deg += radToDeg(std::abs(aa.angle()));
  current = next;
}

void Episode::State::mapFrame(const Frame& f, int t, bool planning) {
  if (t == 0 || (t + 1) % cfg.mapping_every == 0 || planning) {
    {
      const ScopeTimer timer(&times.occupancy);
      integrateDepth(grid, f.depth, f.camera, f.T_W_C);
    }
    const ScopeTimer timer(&times.mapping, planning ? &times.planning_frame_mapping : nullptr);
    mapper.update(f, t);
  }
  if (t % cfg.keyframe_every == 0 && (t == 0 || !planning)) mapper.addKeyframe(f, t);
}

void Episode::State::detectOnPath(const Frame& f, int t) {
  const ScopeTimer timer(&times.detection, &times.selection, &times.planning);
  path_detections.push_back(detectOn(f, t));
}

void Episode::State::advance() {
  while (frame_t < max_frames) {
    if (stop && stop->load()) {
      result.interrupted = true;
      break;
    }
    const bool planning = source ? source->planningFrame(frame_t) : queue.empty();
    Frame f;
    if (source) {
      // A replay: the recorded frame at its pose; what the planning steps queued is not walked.
      {
        const ScopeTimer timer(&times.render);
        f = source->frame(frame_t);
      }
      if (frame_t > 0) moveTo(f.T_W_C);
      current = f.T_W_C;
      queue.clear();
    } else {
      if (!planning) moveToNextPose();
      const ScopeTimer timer(&times.render);
      f = sim.render(current);
    }
    trajectory.push_back(current);
    if (exporter) {
      const ScopeTimer timer(&times.output);
      exporter->add(f, frame_t, planning);
    }
    if (frame_observer) frame_observer(f);
    mapFrame(f, frame_t, planning);
    if (std::binary_search(budgets.begin(), budgets.end(), frame_t + 1)) {
      snapshot(frame_t + 1);
      prog.last_budget = frame_t + 1;
    }
    ++frames_since_detection;
    if (!planning && detectionDue(frame_t, false)) detectOnPath(f, frame_t);
    if (planning && (frame_t + 1 < max_frames || (source && source->stepAtLastFrame()))) {
      beginPlanStep(f);
      if (deciding) return;  // the frame ends with its planning step, in step()
    }
    endFrame();
  }
  finish();
}

void Episode::State::endFrame() {
  result.frames = frame_t + 1;
  if (progress) {
    prog.frame = frame_t + 1;
    prog.elapsed_s = since(t_start);
    prog.pool = pool.size();
    prog.gaussians = mapper.map().size();
    prog.stage = pool.stage();
    progress(prog);
  }
  ++frame_t;
}

void Episode::State::finish() {
  if (exporter) {
    const ScopeTimer timer(&times.output);
    exporter->finish();
  }
  if (writing()) {
    {
      const ScopeTimer timer(&times.output);
      writeTrajectory();
      writeFinal();
    }
    writeMetrics(!result.interrupted);
  }
  times.planning_steps = planning_steps;
  syncSelectionProfile();
  result.times = times;
  finished = true;
}

void Episode::start(const std::atomic<bool>* stop, std::function<void(const EpisodeProgress&)> progress) {
  State& s = *s_;
  if (s.started) throw ConfigError("Episode::start: the episode has started already (an Episode runs once; make another)");
  s.started = true;
  s.stop = stop;
  s.progress = std::move(progress);
  s.t_start = Clock::now();
  // The evaluator first: a scene it cannot sample (no area) fails before any file is written.
  if (s.evaluate) {
    const std::optional<EvalCache> cache = EvalCache::open(s.cache_options);
    s.evaluator = std::make_unique<Evaluator>(s.scene, s.sim, s.cfg.eval, cache ? &*cache : nullptr);
    s.result.eval_cache = s.evaluator->cacheOutcome();
    if (!s.evaluator->cacheError().empty()) warnCacheUnwritable(s.evaluator->cacheError());
  }
  if (s.writing()) {
    writeOutputMarker(s.out_dir, runOutputKind());  // what makes it a run directory (output_dir.h)
    s.writeConfig();
  }
  s.times.setup += since(s.t_start);
  s.budgets = s.cfg.budgets;
  std::sort(s.budgets.begin(), s.budgets.end());
  if (s.source) {  // a replay ends with its recording: the budgets past it become its length
    const int n = s.source->size();
    bool cut = false;
    while (!s.budgets.empty() && s.budgets.back() > n) s.budgets.pop_back(), cut = true;
    if (cut && (s.budgets.empty() || s.budgets.back() < n)) s.budgets.push_back(n);
  }
  s.max_frames = s.budgets.back();
  s.current = s.scene.start_T_W_C;
  s.prog.max_frames = s.max_frames;
  s.advance();
}

bool Episode::started() const { return s_->started; }
bool Episode::done() const { return s_->finished; }

const Decision& Episode::decision() const {
  if (!s_->deciding) {
    throw ConfigError(std::string("Episode::decision: no decision is pending (") +
                      (s_->started ? "the episode is done" : "call start() first") + ")");
  }
  return s_->decision;
}

void Episode::step(std::size_t choice) {
  State& s = *s_;
  if (!s.deciding) {
    throw ConfigError(std::string("Episode::step: no decision is pending (") +
                      (s.started ? "the episode is done" : "call start() first") + ")");
  }
  if (choice >= s.decision.candidates.size()) {
    throw ConfigError("Episode::step: choice " + std::to_string(choice) + " is not an index into the " +
                      std::to_string(s.decision.candidates.size()) + " candidates of frame " + std::to_string(s.decision.frame));
  }
  s.deciding = false;
  s.resolve(choice);
  if (s.deciding) return;  // the target was unreachable: the same step asks again
  s.endFrame();
  s.advance();
}

const EpisodeResult& Episode::result() const { return s_->result; }

EpisodeResult Episode::run(const std::atomic<bool>* stop, const std::function<void(const EpisodeProgress&)>& progress) {
  start(stop, progress);
  while (!done()) step(decision().suggestion.index);
  return s_->result;
}

}  // namespace occamview
