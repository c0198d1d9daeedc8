// The episode on the analytic box room: determinism across runs and thread counts, the budget
// protocol, and the run directory.

#include "occamview/episode/episode.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "occamview/core/error.h"
#include "occamview/core/trajectory_io.h"
#include "occamview/episode/planning_dump.h"
#include "occamview/scene/primitives.h"
#include "test_utils.h"

namespace occamview {
namespace {

using test::slurp;

EpisodeConfig smallConfig(std::uint64_t seed, int threads, std::vector<int> budgets) {
  EpisodeConfig c;
  c.seed = seed;
  c.num_threads = threads;
  c.budgets = std::move(budgets);
  c.eval.gt_density_per_m2 = 0;
  c.eval.gt_points = 20000;
  c.eval.render_views = 2;
  return c;
}

struct RunFiles {
  std::string trajectory, metrics;
  nlohmann::json json;
  EpisodeResult result;
};

Scene boxScene() {
  Scene s = makeBoxRoom(BoxRoomConfig{Vec3f(5.f, 4.f, 2.5f), true, Vec3f(3.f, 1.5f, 0.f), 0.6f});
  // Start in a corner looking across the room at the cube.
  s.start_T_W_C = lookAt(Vec3f(1.0f, 1.0f, 1.4f), (Vec3f(3.3f, 1.8f, 0.3f) - Vec3f(1.0f, 1.0f, 1.4f)).normalized());
  return s;
}

RunFiles runBox(const test::TempDir& dir, const std::string& name, const EpisodeConfig& cfg) {
  static const Scene scene = boxScene();
  Episode e(scene, cfg, dir.str(name));
  RunFiles r;
  r.result = e.run();
  r.trajectory = slurp(dir.str(name + "/trajectory.txt"));
  r.metrics = slurp(dir.str(name + "/metrics.json"));
  r.json = nlohmann::json::parse(r.metrics);
  return r;
}

TEST(Episode, SameSeedSameRunAtOneAndTwoThreadsOtherSeedsDiffer) {
  test::TempDir dir;
  const RunFiles a = runBox(dir, "a", smallConfig(0, 1, {15, 30}));
  const RunFiles b = runBox(dir, "b", smallConfig(0, 2, {15, 30}));
  const RunFiles c = runBox(dir, "c", smallConfig(0, 2, {15, 30}));
  const RunFiles d = runBox(dir, "d", smallConfig(500, 2, {15, 30}));
  EXPECT_EQ(a.trajectory, b.trajectory);
  EXPECT_EQ(a.metrics, b.metrics);
  EXPECT_EQ(b.trajectory, c.trajectory);
  EXPECT_EQ(b.metrics, c.metrics);
  EXPECT_EQ(slurp(dir.str("a/planning.jsonl")), slurp(dir.str("b/planning.jsonl")));
  EXPECT_TRUE(a.trajectory != d.trajectory || a.metrics != d.metrics);
  // It explored: the agent moved and the completion grew.
  const auto& bj = a.json["budgets"];
  ASSERT_EQ(bj.size(), 2u);
  EXPECT_GT(bj[1]["travelled_m"].get<double>(), 0.5);
  EXPECT_GE(bj[1]["observable"]["completion_ratio_pct"].get<double>(), bj[0]["observable"]["completion_ratio_pct"].get<double>());
  EXPECT_TRUE(a.json["complete"].get<bool>());
}

TEST(Episode, BudgetProtocol) {
  test::TempDir dir;
  const RunFiles full = runBox(dir, "full", smallConfig(3, 0, {12, 30}));
  const RunFiles stopped = runBox(dir, "stopped", smallConfig(3, 0, {12}));
  const auto& fb = full.json["budgets"];
  ASSERT_EQ(fb.size(), 2u);
  EXPECT_EQ(fb[0]["frames"], 12);
  EXPECT_EQ(fb[1]["frames"], 30);
  EXPECT_EQ(readTumTrajectory(dir.str("full/trajectory.txt")).size(), 30u);
  EXPECT_EQ(readTumTrajectory(dir.str("stopped/trajectory.txt")).size(), 12u);
  // The run stopped at B = 12 is the f12 snapshot of the longer run: same frames, same metrics.
  ASSERT_EQ(stopped.json["budgets"].size(), 1u);
  EXPECT_EQ(stopped.json["budgets"][0].dump(), fb[0].dump());
  EXPECT_EQ(full.trajectory.substr(0, stopped.trajectory.size()), stopped.trajectory);
  // The per-budget files exist and every pose moved at most 0.1 m and 10° from the previous.
  for (const char* f : {"config.json", "map_f12.ply", "map_f30.ply", "coverage_f12.ply", "planning.jsonl", "occupancy_slice.png",
                        "trajectory.ply", "candidates.ply", "timings.json"}) {
    EXPECT_TRUE(std::filesystem::exists(dir.str(std::string("full/") + f))) << f;
  }
  const auto traj = readTumTrajectory(dir.str("full/trajectory.txt"));
  for (std::size_t i = 1; i < traj.size(); ++i) {
    const Pose& p = traj[i - 1].T_W_C;
    const Pose& q = traj[i].T_W_C;
    EXPECT_LE((q.translation() - p.translation()).norm(), 0.1001f) << i;
    const Eigen::AngleAxisf aa(Eigen::Matrix3f(p.linear().transpose() * q.linear()));
    EXPECT_LE(std::abs(aa.angle()), 10.01f * 3.14159265f / 180.f) << i;
  }
  const auto cfg = nlohmann::json::parse(slurp(dir.str("full/config.json")));
  EXPECT_EQ(cfg["config"]["seed"], 3);
  EXPECT_TRUE(cfg.contains("git_revision"));
}

TEST(Episode, OccamViewWithLambdaZeroOrTauOneIsTheGeometricRun) {
  test::TempDir dir;
  const RunFiles geo = runBox(dir, "geo", smallConfig(0, 0, {30}));
  EpisodeConfig lam0 = smallConfig(0, 0, {30});
  lam0.method = "occamview";
  lam0.occamview.lambda = 0;
  const RunFiles a = runBox(dir, "lam0", lam0);
  EXPECT_EQ(a.trajectory, geo.trajectory);
  EXPECT_EQ(a.json["budgets"].dump(), geo.json["budgets"].dump());
  EpisodeConfig tau1 = smallConfig(0, 0, {30});
  tau1.method = "occamview";
  tau1.occamview.tau = 1.0;
  const RunFiles b = runBox(dir, "tau1", tau1);
  EXPECT_EQ(b.trajectory, geo.trajectory);
  // The OccamView run detected the box and logged its selection.
  const std::string log = slurp(dir.str("lam0/planning.jsonl"));
  EXPECT_NE(log.find("\"selection\""), std::string::npos);
  EXPECT_NE(log.find("\"detection\""), std::string::npos);
}

TEST(Episode, ProxyVariantsAndTheExternalDetector) {
  test::TempDir dir;
  EpisodeConfig gt = smallConfig(0, 0, {30});
  gt.method = "occamview";
  gt.detect_along_path = true;  // every frame, so the cube is surely seen
  gt.detection_every = 1;
  gt.proxy_variant = "gt-box";
  gt.dump_planning_dir = dir.str("dumps");
  runBox(dir, "gt", gt);
  const auto objs = nlohmann::json::parse(slurp(dir.str("gt/objects.json")));
  ASSERT_GE(objs["objects"].size(), 1u) << "the box was detected\n" << slurp(dir.str("gt/planning.jsonl"));
  ASSERT_EQ(objs["selection_objects"].size(), 1u);
  // gt-box: the cube's true box [3, 3.6] × [1.5, 2.1] × [0, 0.6].
  const auto c = objs["selection_objects"][0]["centroid"];
  EXPECT_NEAR(c[0].get<double>(), 3.3, 1e-5);
  EXPECT_NEAR(c[1].get<double>(), 1.8, 1e-5);
  EXPECT_NEAR(c[2].get<double>(), 0.3, 1e-5);
  EXPECT_TRUE(std::filesystem::exists(dir.str("gt/proxies.ply")));
  EXPECT_TRUE(std::filesystem::exists(dir.str("gt/occupancy_proxies.png")));
  EXPECT_FALSE(std::filesystem::is_empty(dir.str("dumps")));
  // Each dump alone reproduces its step's choice and every AC the episode computed (null where
  // pruned, read back as NaN).
  for (const auto& f : std::filesystem::directory_iterator(dir.str("dumps"))) {
    PlanningDump d = loadPlanningDump(f.path().string());
    OccamViewSelector sel(d.config);
    const Selection r = sel.select(SelectionContext{d.grid, d.camera, &d.memory, Pose::Identity(), d.frame}, d.candidates);
    EXPECT_EQ(r.index, d.chosen) << f.path();
    ASSERT_EQ(sel.diagnostics().candidate_ac.size(), d.ac.size()) << f.path();
    for (std::size_t i = 0; i < d.ac.size(); ++i) {
      EXPECT_EQ(std::isnan(sel.diagnostics().candidate_ac[i]), std::isnan(d.ac[i])) << f.path() << " " << i;
      if (!std::isnan(d.ac[i])) {
        EXPECT_EQ(sel.diagnostics().candidate_ac[i], d.ac[i]) << f.path() << " " << i;
      }
    }
  }

  EpisodeConfig rc = gt;
  rc.proxy_variant = "random-center";
  rc.dump_planning_dir.clear();
  runBox(dir, "rc", rc);
  const auto robjs = nlohmann::json::parse(slurp(dir.str("rc/objects.json")));
  ASSERT_EQ(robjs["selection_objects"].size(), robjs["objects"].size());
  // Same box sizes, other centres.
  const auto& a = robjs["objects"][0];
  const auto& b = robjs["selection_objects"][0];
  for (int k = 0; k < 3; ++k) {
    EXPECT_NEAR(a["extent_max"][k].get<double>() - a["extent_min"][k].get<double>(),
                b["extent_max"][k].get<double>() - b["extent_min"][k].get<double>(), 1e-9);
  }
  EXPECT_NE(a["centroid"].dump(), b["centroid"].dump());

  // An external detector that answers every request with one box in the image centre; a second
  // one that crashes: the episode goes on and logs it.
  EpisodeConfig ext = smallConfig(0, 0, {25});
  ext.method = "occamview";
  ext.detect_along_path = true;
  ext.detection_every = 1;
  ext.detector_type = "external";
  ext.detector_command =
      "while read -r l; do echo '{\"detections\": [{\"box\": [120, 60, 180, 110], \"label\": \"thing\", \"score\": 0.9}]}'; done";
  runBox(dir, "ext", ext);
  EXPECT_EQ(nlohmann::json::parse(slurp(dir.str("ext/objects.json")))["objects"][0]["label"], "thing");
  ext.detector_command = "exit 1";
  const RunFiles crashed = runBox(dir, "ext_crash", ext);
  EXPECT_TRUE(crashed.json["complete"].get<bool>());
  EXPECT_NE(slurp(dir.str("ext_crash/planning.jsonl")).find("errors"), std::string::npos);
}

std::vector<nlohmann::json> planningLines(const std::string& file) {
  std::vector<nlohmann::json> out;
  std::istringstream in(slurp(file));
  for (std::string line; std::getline(in, line);) out.push_back(nlohmann::json::parse(line));
  return out;
}

// The frames the detector ran on, from planning.jsonl (planning-step detections and the path
// detections logged at the next step).
std::vector<int> detectionFrames(const std::string& file) {
  std::vector<int> frames;
  for (const auto& j : planningLines(file)) {
    if (j.contains("path_detections"))
      for (const auto& d : j["path_detections"]) frames.push_back(d["frame"].get<int>());
    if (j.contains("detection")) frames.push_back(j["detection"]["frame"].get<int>());
  }
  std::sort(frames.begin(), frames.end());
  return frames;
}

// Eq. 3 as the paper states it: frame 0, then every K frames, on paths as at planning steps; the
// earlier rule (planning steps once K frames arrived) stays selectable.
TEST(Episode, DetectionScheduleFrameZeroThenEveryKFramesAndTheEarlierRule) {
  test::TempDir dir;
  EpisodeConfig c = smallConfig(0, 0, {40});
  c.method = "occamview";
  c.detection_every = 5;
  runBox(dir, "paper", c);
  const auto frames = detectionFrames(dir.str("paper/planning.jsonl"));
  ASSERT_FALSE(frames.empty());
  EXPECT_EQ(frames.front(), 0);
  // Every K frames: consecutive detections exactly K apart (the last planning step of the run is
  // at most K before the end, and later path detections are logged at no step).
  for (std::size_t i = 1; i < frames.size(); ++i) EXPECT_EQ(frames[i] - frames[i - 1], 5) << i;
  EXPECT_GE(frames.size(), 6u);
  const auto lines = planningLines(dir.str("paper/planning.jsonl"));
  ASSERT_TRUE(lines[0].contains("detection")) << lines[0].dump();
  EXPECT_GE(lines[0]["objects"].get<int>(), 1) << "the first decision sees the cube";

  EpisodeConfig old = c;
  old.detect_first_frame = false;
  old.detect_along_path = false;
  runBox(dir, "old", old);
  const auto old_lines = planningLines(dir.str("old/planning.jsonl"));
  EXPECT_FALSE(old_lines[0].contains("detection"));
  EXPECT_EQ(old_lines[0]["objects"].get<int>(), 0) << "the earlier rule's first step is blind";
  for (const auto& j : old_lines) EXPECT_FALSE(j.contains("path_detections"));
  int prev = 0;
  for (const auto& j : old_lines) {
    if (!j.contains("detection")) continue;
    const int f = j["detection"]["frame"].get<int>();
    EXPECT_GE(f - prev, prev == 0 ? 4 : 5) << "at least K frames apart";
    prev = f;
  }
}

// detector.vocabulary coco: the oracle keeps only classes a COCO detector can name; the box room's
// cube ("box") is not one of them.
TEST(Episode, OracleWithCocoVocabularySeesNoBox) {
  test::TempDir dir;
  EpisodeConfig c = smallConfig(0, 0, {20});
  c.method = "occamview";
  c.detector_vocabulary = "coco";
  runBox(dir, "coco", c);
  EXPECT_EQ(nlohmann::json::parse(slurp(dir.str("coco/objects.json")))["objects"].size(), 0u);
  c.detector_vocabulary = "all";
  runBox(dir, "all", c);
  EXPECT_GE(nlohmann::json::parse(slurp(dir.str("all/objects.json")))["objects"].size(), 1u);
}

// detector.resolution: the detector sees the view rendered at its size; its boxes come back in
// the sensor frame's pixels (the oracle's box of the cube agrees with the sensor-size one to the
// pixel rounding of the finer image).
TEST(Episode, DetectorResolutionBoxesComeBackInSensorPixels) {
  const Scene scene = boxScene();
  EpisodeConfig c;
  c.method = "occamview";
  c.detector_resolution = "1200x680";
  c.validate();
  const Simulator sim(scene, c.simulatorConfig());
  auto det = makeDetector(c, scene, "");
  const Frame f = sim.render(scene.start_T_W_C);
  double render_small = 0, render_big = 0;
  const auto small = detectAtResolution(*det, sim, f, c.camera(), 0, &render_small);
  const auto big = detectAtResolution(*det, sim, f, c.detectorCamera(), 0, &render_big);
  EXPECT_EQ(render_small, 0.0) << "the sensor frame itself";
  EXPECT_GT(render_big, 0.0) << "a view rendered for the detector";
  ASSERT_EQ(small.size(), 1u);
  ASSERT_EQ(big.size(), 1u);
  EXPECT_NEAR(big[0].x0, small[0].x0, 1.0);
  EXPECT_NEAR(big[0].x1, small[0].x1, 1.0);
  EXPECT_NEAR(big[0].y0, small[0].y0, 1.0);
  EXPECT_NEAR(big[0].y1, small[0].y1, 1.0);
  c.detector_resolution = "1200by680";
  EXPECT_THROW(c.validate(), ConfigError);
}

// info_gain.compare_downscales logs the floor IG at other resolutions would give and changes
// nothing else.
TEST(Episode, IgResolutionComparisonIsLoggedAndChangesNothing) {
  test::TempDir dir;
  EpisodeConfig c = smallConfig(0, 0, {25});
  c.method = "occamview";
  const RunFiles a = runBox(dir, "plain", c);
  c.compare_ig_downscales = {2, 1};
  const RunFiles b = runBox(dir, "compare", c);
  EXPECT_EQ(a.trajectory, b.trajectory);
  int logged = 0;
  for (const auto& j : planningLines(dir.str("compare/planning.jsonl"))) {
    if (!j.contains("ig_resolution")) continue;
    ++logged;
    ASSERT_EQ(j["ig_resolution"].size(), 3u);
    EXPECT_EQ(j["ig_resolution"][0]["downscale"], 4);
    EXPECT_EQ(j["ig_resolution"][2]["pixels"], 300 * 170);
    for (const auto& r : j["ig_resolution"]) EXPECT_GE(r["floor_size"].get<int>(), 1);
  }
  EXPECT_GT(logged, 0);
}

TEST(Episode, StopFlagEndsTheRunWithCompletedBudgetsIntact) {
  test::TempDir dir;
  static const Scene scene = makeBoxRoom();
  Episode e(scene, smallConfig(0, 0, {5, 30}), dir.str("r"));
  std::atomic<bool> stop{false};
  const EpisodeResult r = e.run(&stop, [&](const EpisodeProgress& p) {
    if (p.frame == 8) stop = true;
  });
  EXPECT_TRUE(r.interrupted);
  EXPECT_EQ(r.frames, 8);
  ASSERT_EQ(r.budgets.size(), 1u);
  const auto m = nlohmann::json::parse(slurp(dir.str("r/metrics.json")));
  EXPECT_FALSE(m["complete"].get<bool>());
  ASSERT_EQ(m["budgets"].size(), 1u);
  EXPECT_EQ(m["budgets"][0]["budget"], 5);
  EXPECT_TRUE(std::filesystem::exists(dir.str("r/map_f5.ply")));
  EXPECT_FALSE(std::filesystem::exists(dir.str("r/map_f30.ply")));
}

// The caller-driven loop: taking the suggestion at every decision is run(), file for file; another
// choice is logged as external and changes the path; misuse is a clear error.
TEST(Episode, SteppingWithTheSuggestionIsTheRunAndOtherChoicesAreExternal) {
  test::TempDir dir;
  static const Scene scene = boxScene();
  const EpisodeConfig cfg = smallConfig(0, 0, {15, 40});
  Episode whole(scene, cfg, dir.str("run"));
  whole.run();
  Episode stepped(scene, cfg, dir.str("stepped"));
  EXPECT_THROW(stepped.decision(), ConfigError);  // not started
  EXPECT_THROW(stepped.step(0), ConfigError);
  stepped.start();
  EXPECT_THROW(stepped.start(), ConfigError);  // an Episode runs once
  int decisions = 0;
  while (!stepped.done()) {
    const Decision& d = stepped.decision();
    ASSERT_FALSE(d.candidates.empty());
    ASSERT_LT(d.suggestion.index, d.candidates.size());
    EXPECT_EQ(d.frame + 1, static_cast<int>(stepped.trajectory().size()));  // it stands at the asking frame
    EXPECT_THROW(stepped.step(d.candidates.size()), ConfigError);
    stepped.step(d.suggestion.index);
    ++decisions;
  }
  EXPECT_GT(decisions, 1);
  EXPECT_THROW(stepped.step(0), ConfigError);  // done
  for (const char* f : {"metrics.json", "trajectory.txt", "planning.jsonl", "planning_scene.jsonl"}) {
    EXPECT_EQ(slurp(dir.str(std::string("run/") + f)), slurp(dir.str(std::string("stepped/") + f))) << f;
  }
  EXPECT_TRUE(stepped.result().budgets.size() == 2 && !stepped.result().interrupted);

  // The last candidate instead of the suggestion, wherever they differ.
  Episode other(scene, cfg, dir.str("other"));
  other.start();
  int external = 0;
  while (!other.done()) {
    const Decision& d = other.decision();
    const std::size_t pick = d.candidates.size() - 1;
    external += pick != d.suggestion.index;
    other.step(pick);
  }
  ASSERT_GT(external, 0);
  const std::string log = slurp(dir.str("other/planning.jsonl"));
  EXPECT_NE(log.find("\"reason\":\"external\""), std::string::npos) << log.substr(0, 400);
  EXPECT_NE(slurp(dir.str("other/trajectory.txt")), slurp(dir.str("run/trajectory.txt")));
}

// Without a run directory nothing is serialised: the same run, and no file written.
TEST(Episode, WithoutARunDirectoryTheResultIsTheSame) {
  test::TempDir dir;
  static const Scene scene = boxScene();
  const EpisodeConfig cfg = smallConfig(0, 0, {15});
  Episode written(scene, cfg, dir.str("w"));
  const EpisodeResult a = written.run();
  Episode silent(scene, cfg, "");
  const EpisodeResult b = silent.run();
  EXPECT_EQ(metricsJson(scene.name, "geometric", 0, a.budgets, true), metricsJson(scene.name, "geometric", 0, b.budgets, true));
  EXPECT_EQ(written.trajectory().size(), silent.trajectory().size());
}

}  // namespace
}  // namespace occamview
