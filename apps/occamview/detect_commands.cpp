// occamview detect … : run a detector on rendered views of a scene, and with --score compare its
// boxes with the ground truth of the instance image (docs/detectors.md).

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <iomanip>
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>

#include "commands.h"
#include "occamview/core/error.h"
#include "occamview/core/file_io.h"
#include "occamview/core/png_io.h"
#include "occamview/core/rng.h"
#include "occamview/core/scope_timer.h"
#include "occamview/core/trajectory_io.h"
#include "occamview/episode/episode.h"
#include "occamview/episode/output_dir.h"
#include "occamview/episode/planning_log.h"
#include "occamview/eval/evaluator.h"
#include "occamview/objects/detection_score.h"
#include "occamview/objects/object_memory.h"
#include "occamview/objects/onnx_detector.h"
#include "occamview/objects/segments_detector.h"
#include "occamview/scene/scene_io.h"
#include "occamview/sim/simulator.h"

namespace occamview::cli {

ImageRgb8 drawBoxes(const ImageRgb8& rgb, const std::vector<Detection>& dets) {
  ImageRgb8 out = rgb;
  for (const auto& d : dets) {
    const std::size_t h = std::hash<std::string>{}(d.label);
    const std::uint8_t c[3] = {static_cast<std::uint8_t>(80 + h % 176), static_cast<std::uint8_t>(80 + (h >> 8) % 176),
                               static_cast<std::uint8_t>(80 + (h >> 16) % 176)};
    const int x0 = std::clamp(static_cast<int>(d.x0), 0, out.width() - 1),
              x1 = std::clamp(static_cast<int>(d.x1) - 1, 0, out.width() - 1);
    const int y0 = std::clamp(static_cast<int>(d.y0), 0, out.height() - 1),
              y1 = std::clamp(static_cast<int>(d.y1) - 1, 0, out.height() - 1);
    for (int t = 0; t < 2; ++t) {
      for (int x = x0; x <= x1; ++x)
        for (int k = 0; k < 3; ++k) out.at(x, std::min(y0 + t, y1), k) = out.at(x, std::max(y1 - t, y0), k) = c[k];
      for (int y = y0; y <= y1; ++y)
        for (int k = 0; k < 3; ++k) out.at(std::min(x0 + t, x1), y, k) = out.at(std::max(x1 - t, x0), y, k) = c[k];
    }
  }
  return out;
}

namespace {

struct DetectOptions {
  std::vector<std::string> scene_dirs;
  std::string out_dir, config_file, pose_text, poses_file, run_dir, gt_vocabulary = "coco";
  double match_margin_m = 0.1;
  std::vector<std::string> sets;
  int every = 1, random_views = 0, min_area_px = 100;
  std::uint64_t seed = 0;
  bool score = false, no_images = false, overwrite = false, class_agnostic = false;
};

// The segments detector's view of a frame: structure dark grey, rejected segments light grey, no
// depth black, each kept segment in its own colour, beside the colour image with the boxes.
ImageRgb8 segmentsImage(const ImageRgb8& boxes, const SegmentsResult& r) {
  ImageRgb8 out(2 * r.width, r.height, 3);
  for (int y = 0; y < r.height; ++y)
    for (int x = 0; x < r.width; ++x) {
      for (int k = 0; k < 3; ++k) out.at(x, y, k) = boxes.at(x, y, k);
      const std::int32_t l =
          r.label[static_cast<std::size_t>(y) * static_cast<std::size_t>(r.width) + static_cast<std::size_t>(x)];
      std::uint8_t c[3] = {0, 0, 0};
      if (l == -2) c[0] = c[1] = c[2] = 70;
      if (l == -3) c[0] = c[1] = c[2] = 170;
      if (l >= 0) {
        const auto h = static_cast<std::uint32_t>(l + 1) * 2654435761u;
        c[0] = static_cast<std::uint8_t>(60 + (h >> 8) % 196);
        c[1] = static_cast<std::uint8_t>(60 + (h >> 16) % 196);
        c[2] = static_cast<std::uint8_t>(60 + (h >> 24) % 196);
      }
      for (int k = 0; k < 3; ++k) out.at(r.width + x, y, k) = c[k];
    }
  return out;
}

std::vector<Pose> viewPoses(const DetectOptions& o, const std::string& scene_dir, const Scene& scene, const Simulator& sim) {
  std::vector<Pose> poses;
  if (!o.pose_text.empty()) {
    poses.push_back(parsePoseTum(o.pose_text, "--pose"));
  } else if (!o.poses_file.empty()) {
    const auto traj = readTumTrajectory(o.poses_file);
    for (std::size_t i = 0; i < traj.size(); i += static_cast<std::size_t>(o.every)) poses.push_back(traj[i].T_W_C);
  } else if (o.random_views > 0) {
    // The held-out views' rule over the free space reachable from the scene's start.
    const ReachableSpace space = reachableSpace(sim.raycaster(), scene.bounds_W, scene.start_T_W_C.translation().cast<double>(),
                                                EvalConfig{}.observable_voxel_m);
    std::mt19937_64 rng = rngStream(o.seed, RngStream::kDetectViews);
    poses = randomViewPoses(space, o.random_views, rng);
    if (poses.empty()) throw ConfigError("--random-views: " + scene_dir + " has no free space reachable from its start pose");
  } else {
    poses.push_back(scene.start_T_W_C);
  }
  return poses;
}

nlohmann::json scoreJson(const DetectionScore& s) {
  nlohmann::json j = {{"views", s.views}, {"gt_boxes", s.gt_boxes}, {"detections", s.detections}};
  j["ap50"] = std::isfinite(s.ap50) ? nlohmann::json(s.ap50) : nlohmann::json(nullptr);
  for (const auto& [f, r] : s.recall_at_fp_per_view) j["recall_at_fp_per_view"].push_back({{"fp_per_view", f}, {"recall", r}});
  for (const auto& t : s.thresholds) {
    j["thresholds"].push_back({{"score", t.score},
                               {"recall", t.recall},
                               {"precision", std::isfinite(t.precision) ? nlohmann::json(t.precision) : nlohmann::json(nullptr)},
                               {"fp_per_view", t.false_positives_per_view},
                               {"true_positives", t.true_positives},
                               {"false_positives", t.false_positives}});
  }
  for (const auto& [c, ft] : s.per_class) j["per_class"][c] = {{"found", ft.first}, {"total", ft.second}};
  return j;
}

// The run config with the command's settings, and the options checked.
EpisodeConfig detectConfig(const DetectOptions& o) {
  EpisodeConfig cfg;
  if (!o.config_file.empty()) cfg = loadEpisodeConfig(o.config_file, cfg);
  for (const auto& s : o.sets) cfg = applySetting(s, cfg);
  cfg.validate();
  if (o.every < 1) throw ConfigError("--every: " + std::to_string(o.every) + " is not >= 1");
  if (o.min_area_px < 1) throw ConfigError("--min-area: " + std::to_string(o.min_area_px) + " is not >= 1");
  if (o.gt_vocabulary != "coco" && o.gt_vocabulary != "all") {
    throw ConfigError("--gt-vocabulary: '" + o.gt_vocabulary + "' is not coco or all");
  }
  if (o.scene_dirs.size() > 1 && (!o.pose_text.empty() || !o.poses_file.empty())) {
    throw ConfigError("--pose/--poses: one --scene only (several scenes take --random-views)");
  }
  return cfg;
}

// What the views of every scene gave: detections.jsonl's lines, counts and times, and the views
// with their ground truth for --score.
struct DetectTally {
  std::string lines, detector_name;
  std::map<std::string, int> labels;
  std::size_t total = 0, kept = 0, n_views = 0;
  double score_sum = 0, render_s = 0, detect_s = 0;
  std::vector<ScoredView> scored;
};

// Renders and detects every view of scene `si`, writing boxes_NNNNN.png unless --no-images.
void detectScene(const DetectOptions& o, const EpisodeConfig& cfg, const PinholeCamera& det_cam, std::size_t si, DetectTally& t) {
  const std::string& scene_dir = o.scene_dirs[si];
  const Scene scene = readSceneDir(scene_dir);
  const Simulator sim(scene, cfg.simulatorConfig());
  const std::vector<Pose> poses = viewPoses(o, scene_dir, scene, sim);
  const std::string frames = (std::filesystem::path(o.out_dir) / "detector_frames").string();
  auto detector = makeDetector(cfg, scene, o.scene_dirs.size() > 1 ? frames + "/" + std::to_string(si) : frames);
  t.detector_name = detector->name();
  // GT: visible non-structural instances; with --gt-vocabulary coco only those a COCO detector can name.
  std::vector<std::string> classes;
  std::vector<std::uint8_t> eligible;
  for (const auto& ob : scene.objects) {
    classes.push_back(ob.class_name);
    eligible.push_back(!ob.structural && (o.gt_vocabulary == "all" || cocoNameable(ob.class_name)));
  }
  for (std::size_t i = 0; i < poses.size(); ++i, ++t.n_views) {
    auto t0 = SteadyClock::now();
    const Frame f = sim.render(poses[i]);
    t.render_s += secondsSince(t0);
    t0 = SteadyClock::now();
    double big_render_s = 0;
    const auto dets = detectAtResolution(*detector, sim, f, det_cam, static_cast<int>(i), &big_render_s);
    t.detect_s += secondsSince(t0) - big_render_s;
    t.render_s += big_render_s;
    nlohmann::json j = {{"view", t.n_views},
                        {"scene", scene_dir},
                        {"pose_tum", formatPoseTum(poses[i])},
                        {"detections", nlohmann::json::array()}};
    for (const auto& d : dets) {
      j["detections"].push_back({{"box", {d.x0, d.y0, d.x1, d.y1}}, {"label", d.label}, {"score", d.score}});
      ++t.labels[d.label];
      t.score_sum += d.score;
      t.kept += d.score >= cfg.occamview.tau_conf;
    }
    if (o.score) {
      ScoredView v{groundTruthBoxes(f.instance, classes, eligible, o.min_area_px), dets};
      for (const auto& g : v.gt)
        j["gt"].push_back({{"box", {g.x0, g.y0, g.x1, g.y1}}, {"label", g.label}, {"area_px", g.area_px}});
      t.scored.push_back(std::move(v));
    }
    t.total += dets.size();
    t.lines += j.dump() + "\n";
    if (!o.no_images) {
      char name[32];
      std::snprintf(name, sizeof name, "boxes_%05zu.png", t.n_views);
      ImageRgb8 img = drawBoxes(f.rgb, dets);
      // The segments detector also shows its segments (at the sensor size only: its boxes are those).
      if (cfg.detector_type == "segments" && det_cam.width == f.camera.width && det_cam.height == f.camera.height)
        img = segmentsImage(img, SegmentsDetector(cfg.segments, cfg.detector.score_threshold).segment(f));
      writePng8((std::filesystem::path(o.out_dir) / name).string(), img);
    }
  }
}

// --score: the table on the terminal and score.json.
void writeScore(const DetectOptions& o, const EpisodeConfig& cfg, const PinholeCamera& det_cam, const DetectTally& t) {
  const double n = static_cast<double>(t.n_views);
  const DetectionScore s =
      scoreDetections(t.scored, {0.1, 0.25, 0.5, 1.0}, {0.2, 0.25, 0.3, 0.35, 0.4, 0.5, 0.6}, 0.5, o.class_agnostic);
  std::cout << "ground truth: " << s.gt_boxes << " objects (≥ " << o.min_area_px << " visible px, " << o.gt_vocabulary
            << " vocabulary, structure out)\n";
  std::cout << "AP50 (" << (o.class_agnostic ? "class-agnostic" : "label match") << ") " << fmt(s.ap50, 3) << "\n";
  std::cout << "recall at ≤";
  for (const auto& [f, r] : s.recall_at_fp_per_view) std::cout << " " << fmt(f) << ":" << fmt(r, 3);
  std::cout << " false positives per view\n";
  std::cout << "score ≥   recall  precision  FP/view\n";
  for (const auto& th : s.thresholds) {
    std::cout << "  " << fmt(th.score) << "    " << fmt(th.recall, 3) << "   " << fmt(th.precision, 3) << "      "
              << fmt(th.false_positives_per_view, 2) << "\n";
  }
  std::cout << "recall per class (every returned box):";
  for (const auto& [c, ft] : s.per_class) std::cout << " " << c << " " << ft.first << "/" << ft.second << ";";
  std::cout << "\n";
  std::cout << "time per frame: detector " << fmt(t.detect_s / n, 3) << " s, render " << fmt(t.render_s / n, 3) << " s\n";
  nlohmann::json j = scoreJson(s);
  j["scenes"] = o.scene_dirs;
  j["detector"] = t.detector_name;
  j["config"] = nlohmann::json::parse(episodeConfigJson(cfg))["detector"];
  j["supersample"] = cfg.supersample;
  j["sensor"] = {cfg.width, cfg.height};
  j["detector_resolution"] = {det_cam.width, det_cam.height};
  j["min_area_px"] = o.min_area_px;
  j["gt_vocabulary"] = o.gt_vocabulary;
  j["class_agnostic"] = o.class_agnostic;
  j["seconds_per_frame"] = {{"detector", t.detect_s / n}, {"render", t.render_s / n}};
  writeFileAtomically((std::filesystem::path(o.out_dir) / "score.json").string(), j.dump(2) + "\n");
  std::cout << "wrote " << o.out_dir << "/score.json and detections.jsonl" << (o.no_images ? "" : ", boxes_*.png") << "\n";
}

// Runs the run config's detector on rendered views: what the OccamView memory would be fed; with
// --score, against the instance image's boxes.
int detectViews(const DetectOptions& o) {
  const EpisodeConfig cfg = detectConfig(o);
  const PinholeCamera det_cam = cfg.detectorCamera();
  if (!o.poses_file.empty()) readTumTrajectory(o.poses_file);  // a bad view file is said before the output is looked at
  const bool created = prepareOutputDir(o.out_dir, detectOutputKind(), o.overwrite);
  writeOutputMarker(o.out_dir, detectOutputKind());
  DetectTally t;
  try {
    for (std::size_t si = 0; si < o.scene_dirs.size(); ++si) detectScene(o, cfg, det_cam, si, t);
  } catch (...) {
    // A rejected model or a bad view file: no directory of ours is left behind.
    std::error_code ec;
    if (created) std::filesystem::remove_all(o.out_dir, ec);
    throw;
  }
  writeFileAtomically((std::filesystem::path(o.out_dir) / "detections.jsonl").string(), t.lines);
  const double n = static_cast<double>(t.n_views);
  const std::string size = std::to_string(cfg.width) + "×" + std::to_string(cfg.height);
  const std::string det_size = std::to_string(det_cam.width) + "×" + std::to_string(det_cam.height);
  std::cout << t.detector_name << " on " << t.n_views << " views of " << size << " (detector frames " << det_size
            << ", sim.supersample " << cfg.supersample << "): " << t.total << " detections ("
            << fmt(static_cast<double>(t.total) / n) << " per view, " << fmt(static_cast<double>(t.kept) / n)
            << " per view at score ≥ τ_conf " << fmt(cfg.occamview.tau_conf) << ", mean score "
            << (t.total ? fmt(t.score_sum / static_cast<double>(t.total)) : std::string("-")) << ")\n";
  if (o.score) {
    writeScore(o, cfg, det_cam, t);
    return 0;
  }
  for (const auto& [label, count] : t.labels) std::cout << "  " << label << ": " << count << "\n";
  std::cout << "wrote " << o.out_dir << "/detections.jsonl" << (o.no_images ? "" : " and boxes_*.png") << "\n";
  return 0;
}

// --run: the episode's detection frames again, in its order, through its detector and its
// object memory (confirmation included), and the memory against the ground-truth instances
// visible in those frames.
struct MemoryScore {
  std::size_t objects = 0, tentative = 0, above_tau = 0, matched = 0, visible = 0;
  std::map<std::string, std::pair<std::size_t, std::size_t>> per_class;  // found, visible
};

// Greedy by weight: an object above τ_conf matches the visible GT instance whose box, grown by
// the margin, holds its centroid (the nearest box centre among several); each instance once.
MemoryScore scoreMemory(const ObjectMemory& mem, const Scene& scene, const std::vector<std::uint8_t>& visible, double tau,
                        double margin) {
  MemoryScore s;
  s.objects = mem.objects().size();
  s.tentative = mem.tentative().size();
  for (std::size_t id = 0; id < visible.size(); ++id)
    if (visible[id]) {
      ++s.visible;
      ++s.per_class[scene.objects[id].class_name].second;
    }
  std::vector<std::size_t> order;
  for (std::size_t k = 0; k < mem.objects().size(); ++k)
    if (mem.objects()[k].weight >= tau) order.push_back(k);
  s.above_tau = order.size();
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t a, std::size_t b) { return mem.objects()[a].weight > mem.objects()[b].weight; });
  std::vector<std::uint8_t> taken(visible.size(), 0);
  for (std::size_t k : order) {
    const Vec3f c = mem.objects()[k].centroid_W.cast<float>();
    std::size_t best = visible.size();
    float best_d = std::numeric_limits<float>::infinity();
    for (std::size_t id = 0; id < visible.size(); ++id) {
      if (!visible[id] || taken[id]) continue;
      const Aabb& b = scene.objects[id].aabb_W;
      const auto m = static_cast<float>(margin);
      if (((b.min.array() - m) > c.array()).any() || ((b.max.array() + m) < c.array()).any()) continue;
      const float d = (0.5f * (b.min + b.max) - c).norm();
      if (d < best_d) {
        best_d = d;
        best = id;
      }
    }
    if (best == visible.size()) continue;
    taken[best] = 1;
    ++s.matched;
    ++s.per_class[scene.objects[best].class_name].first;
  }
  return s;
}

int detectRun(const DetectOptions& o) {
  const std::string run = o.run_dir;
  const std::string config_path = (std::filesystem::path(run) / "config.json").string();
  nlohmann::json run_json;
  try {
    run_json = nlohmann::json::parse(readTextFile(config_path, "run config"));
  } catch (const nlohmann::json::exception& e) {
    throw FormatError(config_path + ": not JSON (" + e.what() + ")");
  }
  if (!run_json.contains("config") || !run_json["config"].is_object())
    throw FormatError(run + "/config.json: no \"config\" object (not a run directory of this program)");
  EpisodeConfig cfg = parseEpisodeConfig(run_json["config"].dump(), run + "/config.json");
  for (const auto& s : o.sets) cfg = applySetting(s, cfg);
  cfg.validate();
  std::string scene_dir = o.scene_dirs.empty() ? std::string{} : o.scene_dirs.front();
  if (scene_dir.empty()) scene_dir = run_json.value("/scene/dir"_json_pointer, std::string{});
  if (scene_dir.empty()) throw ConfigError("--run: " + run + "/config.json names no scene directory; give --scene");
  const Scene scene = readSceneDir(scene_dir);
  const auto traj = readTumTrajectory((std::filesystem::path(run) / "trajectory.txt").string());
  // The detection frames in the episode's order: each planning record's path detections, then its own.
  std::vector<int> frames;
  for (const auto& rec : readPlanningLog((std::filesystem::path(run) / "planning.jsonl").string())) {
    if (rec.contains("path_detections"))
      for (const auto& d : rec["path_detections"]) frames.push_back(d.at("frame").get<int>());
    if (rec.contains("detection")) frames.push_back(rec["detection"].at("frame").get<int>());
  }
  // The path after the last planning step is in no record: its detections follow the schedule
  // (every detection_every frames after the last one along the path).
  if (cfg.detect_along_path && !frames.empty())
    for (int t = frames.back() + cfg.detection_every; static_cast<std::size_t>(t) < traj.size(); t += cfg.detection_every)
      frames.push_back(t);
  for (int t : frames)
    if (t < 0 || static_cast<std::size_t>(t) >= traj.size())
      throw FormatError(run + "/planning.jsonl: detection frame " + std::to_string(t) + " is not in trajectory.txt (" +
                        std::to_string(traj.size()) + " poses)");
  const bool created = prepareOutputDir(o.out_dir, detectOutputKind(), o.overwrite);
  writeOutputMarker(o.out_dir, detectOutputKind());
  (void)created;
  const Simulator sim(scene, cfg.simulatorConfig());
  auto detector = makeDetector(cfg, scene, (std::filesystem::path(o.out_dir) / "detector_frames").string());
  ObjectMemory mem(objectMemoryConfig(cfg));
  const PinholeCamera det_cam = cfg.detectorCamera();
  std::vector<std::uint8_t> visible(scene.objects.size(), 0);
  std::string lines;
  for (int t : frames) {
    const Frame f = sim.render(traj[static_cast<std::size_t>(t)].T_W_C);
    double big = 0;
    const auto dets = detectAtResolution(*detector, sim, f, det_cam, t, &big);
    mem.update(dets, f);
    std::vector<int> area(scene.objects.size(), 0);
    for (int y = 0; y < f.instance.height(); ++y)
      for (int x = 0; x < f.instance.width(); ++x) {
        const int id = f.instance.at(x, y);
        if (id >= 0 && static_cast<std::size_t>(id) < area.size()) ++area[static_cast<std::size_t>(id)];
      }
    for (std::size_t id = 0; id < area.size(); ++id) {
      const bool eligible =
          !scene.objects[id].structural && (o.gt_vocabulary == "all" || cocoNameable(scene.objects[id].class_name));
      if (eligible && area[id] >= o.min_area_px) visible[id] = 1;
    }
    nlohmann::json j = {{"frame", t},
                        {"detections", nlohmann::json::array()},
                        {"objects", mem.objects().size()},
                        {"tentative", mem.tentative().size()}};
    for (const auto& d : dets)
      j["detections"].push_back({{"box", {d.x0, d.y0, d.x1, d.y1}}, {"label", d.label}, {"score", d.score}});
    lines += j.dump() + "\n";
  }
  const MemoryScore s = scoreMemory(mem, scene, visible, cfg.occamview.tau_conf, o.match_margin_m);
  const auto ratio = [](std::size_t a, std::size_t b) {
    return b ? nlohmann::json(static_cast<double>(a) / static_cast<double>(b)) : nlohmann::json(nullptr);
  };
  nlohmann::json j = {{"run", run},
                      {"scene", scene_dir},
                      {"detector", detector->name()},
                      {"detection_frames", frames.size()},
                      {"objects", s.objects},
                      {"tentative", s.tentative},
                      {"objects_above_tau_conf", s.above_tau},
                      {"tau_conf", cfg.occamview.tau_conf},
                      {"visible_instances", s.visible},
                      {"matched", s.matched},
                      {"recall", ratio(s.matched, s.visible)},
                      {"precision", ratio(s.matched, s.above_tau)},
                      {"match_margin_m", o.match_margin_m},
                      {"min_area_px", o.min_area_px},
                      {"gt_vocabulary", o.gt_vocabulary},
                      {"memory", nlohmann::json::parse(episodeConfigJson(cfg))["memory"]}};
  for (const auto& [c, ft] : s.per_class) j["per_class"][c] = {{"found", ft.first}, {"visible", ft.second}};
  writeFileAtomically((std::filesystem::path(o.out_dir) / "detections.jsonl").string(), lines);
  writeFileAtomically((std::filesystem::path(o.out_dir) / "memory_score.json").string(), j.dump(2) + "\n");
  std::cout << detector->name() << " on the " << frames.size() << " detection frames of " << run << ": " << s.objects
            << " objects in memory (" << s.tentative << " tentative), " << s.above_tau << " above τ_conf "
            << fmt(cfg.occamview.tau_conf) << "\n";
  std::cout << "visible ground-truth instances (≥ " << o.min_area_px << " px in a detection frame, " << o.gt_vocabulary
            << " vocabulary): " << s.visible << "; matched " << s.matched << " (recall "
            << (s.visible ? fmt(static_cast<double>(s.matched) / static_cast<double>(s.visible), 3) : std::string("-"))
            << ", precision "
            << (s.above_tau ? fmt(static_cast<double>(s.matched) / static_cast<double>(s.above_tau), 3) : std::string("-"))
            << ")\n";
  std::cout << "found per class:";
  for (const auto& [c, ft] : s.per_class) std::cout << " " << c << " " << ft.first << "/" << ft.second << ";";
  std::cout << "\nwrote " << o.out_dir << "/memory_score.json and detections.jsonl\n";
  return 0;
}

}  // namespace

void registerDetectCommand(CLI::App& app, Action& action) {
  auto d = std::make_shared<DetectOptions>();
  CLI::App* dc =
      app.add_subcommand("detect", "Run a detector on rendered views of a scene; --score compares it with the ground truth");
  auto* dscene =
      dc->add_option("--scene", d->scene_dirs, "Scene directory (repeatable with --random-views: the views of all are pooled)");
  auto* drun = dc->add_option("--run", d->run_dir,
                              "A run directory: its detection frames in order, through its detector and object memory "
                              "(confirmation included), scored against the visible GT instances (memory_score.json)");
  dc->add_option("--match-margin", d->match_margin_m,
                 "--run: an object matches a GT instance whose box grown by this holds its centroid (m)")
      ->capture_default_str();
  auto* dpose = dc->add_option("--pose", d->pose_text, "Camera-to-world pose \"x y z qx qy qz qw\" (default: the scene's start)");
  auto* dposes = dc->add_option("--poses", d->poses_file, "A TUM trajectory (e.g. a run's trajectory.txt)");
  auto* drandom = dc->add_option("--random-views", d->random_views, "N random views in the free space reachable from the start")
                      ->check(nonNegativeInteger());
  dpose->excludes(dposes)->excludes(drandom)->excludes(drun);
  dposes->excludes(drun);
  drandom->excludes(drun);
  dposes->excludes(drandom);
  dc->add_option("--seed", d->seed, "Seed of --random-views")->check(nonNegativeInteger())->capture_default_str();
  dc->add_option("--every", d->every, "With --poses: every n-th pose")->capture_default_str();
  dc->add_flag("--score", d->score,
               "Compare with the instance image's boxes: AP50, recall at FP per view, per class (score.json)");
  dc->add_option("--min-area", d->min_area_px, "--score: a GT object needs this many visible pixels")->capture_default_str();
  dc->add_option("--gt-vocabulary", d->gt_vocabulary, "--score: GT objects of coco (classes a COCO detector names) | all")
      ->capture_default_str();
  dc->add_flag("--class-agnostic", d->class_agnostic,
               "--score: a box matches a GT object of any class (for class-agnostic sources such as segments)");
  dc->add_flag("--no-images", d->no_images, "Do not write boxes_*.png");
  dc->add_option("--config", d->config_file, "YAML run config (detector.*, sim.supersample, width, height, occamview.tau_conf)");
  dc->add_option("--set", d->sets, "Override one setting, e.g. --set detector.type=yolov8 (repeatable)");
  dc->add_option("-o,--output", d->out_dir, "Output directory (missing, empty, or a detect directory with --overwrite)")
      ->required();
  dc->add_flag("--overwrite", d->overwrite, "Replace a detect directory at -o (never a directory of other files)");
  dc->callback([&action, d, dscene] {
    if (d->run_dir.empty() && dscene->count() == 0) throw CLI::RequiredError("--scene");
    action = [d] {
      if (d->run_dir.empty()) return detectViews(*d);
      if (d->scene_dirs.size() > 1) throw ConfigError("--run: one --scene at most (default: the run's own)");
      return detectRun(*d);
    };
  });
}

}  // namespace occamview::cli
