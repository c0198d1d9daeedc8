// Statistics against hand-computed values; protocols; the sweep's resume and shards; the report's
// numbers against the episode files.

#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "occamview/core/error.h"
#include "occamview/experiment/protocol.h"
#include "occamview/experiment/report.h"
#include "occamview/experiment/statistics.h"
#include "occamview/experiment/sweep.h"
#include "occamview/scene/primitives.h"
#include "occamview/scene/scene_io.h"
#include "test_utils.h"

namespace occamview {
namespace {

namespace fs = std::filesystem;

using test::slurp;

// A tiny protocol over the analytic box room (a scene directory): 2 methods × 2 seeds, f12.
struct SweepFixture : ::testing::Test {
  test::TempDir dir;
  std::string proto;
  void SetUp() override {
    Scene s = makeBoxRoom(BoxRoomConfig{Vec3f(5.f, 4.f, 2.5f), true, Vec3f(3.f, 1.5f, 0.f), 0.6f});
    s.start_T_W_C = lookAt(Vec3f(1.0f, 1.0f, 1.4f), (Vec3f(3.3f, 1.8f, 0.3f) - Vec3f(1.0f, 1.0f, 1.4f)).normalized());
    writeSceneDir(s, dir.str("box"));
    proto = dir.str("tiny.yaml");
    std::ofstream(proto)
        << "name: tiny\nscenes:\n  - {name: box, dir: " << dir.str("box") << "}\n"
        << "budgets: [6, 12]\nseeds: [0, 500]\nconfig:\n  eval: {gt_density_per_m2: 0, gt_points: 5000, render_views: 1}\n"
           "  save_maps: false\n  save_labels: true\n"
           "methods:\n  - name: geometric\n    config: {method: geometric}\n"
           "  - name: occamview\n    config: {method: occamview, detection_every: 1, detect_along_path: true}\n";
  }
};

TEST_F(SweepFixture, ShardsEqualOneProcessAndAKilledSweepResumesToTheSameResults) {
  const Protocol p = loadProtocol(proto);
  ASSERT_EQ(expandGrid(p).size(), 4u);
  // One process.
  const SweepSummary one = runSweep(p, dir.str("one"), {});
  EXPECT_EQ(one.ran, 4u);
  // Two shards into one directory.
  SweepOptions s0, s1;
  s0.shard_count = s1.shard_count = 2;
  s1.shard_index = 1;
  EXPECT_EQ(runSweep(p, dir.str("sharded"), s0).ran, 2u);
  EXPECT_EQ(runSweep(p, dir.str("sharded"), s1).ran, 2u);
  // Interrupted: stop during the second episode; a partial directory stays, nothing else.
  std::atomic<bool> stop{false};
  SweepOptions si;
  si.stop = &stop;
  si.progress = [&](const SweepProgress& pr) {
    if (pr.done == 1) stop = true;
  };
  const SweepSummary cut = runSweep(p, dir.str("resumed"), si);
  EXPECT_TRUE(cut.interrupted);
  EXPECT_EQ(cut.ran, 1u);
  const SweepSummary rest = runSweep(p, dir.str("resumed"), {});
  EXPECT_EQ(rest.skipped, 1u);
  EXPECT_EQ(rest.ran, 3u);
  EXPECT_EQ(runSweep(p, dir.str("resumed"), {}).ran, 0u);  // nothing left to do
  for (const auto& e : expandGrid(p)) {
    const std::string rel = e.relativeDir(p);
    const std::string m1 = slurp(fs::path(dir.str("one")) / rel / "metrics.json");
    ASSERT_FALSE(m1.empty()) << rel;
    EXPECT_EQ(slurp(fs::path(dir.str("sharded")) / rel / "metrics.json"), m1) << rel;
    EXPECT_EQ(slurp(fs::path(dir.str("resumed")) / rel / "metrics.json"), m1) << rel;
    EXPECT_EQ(slurp(fs::path(dir.str("resumed")) / rel / "trajectory.txt"),
              slurp(fs::path(dir.str("one")) / rel / "trajectory.txt"));
    EXPECT_FALSE(fs::exists(fs::path(dir.str("resumed")) / (rel + ".partial")));
  }
}

TEST_F(SweepFixture, KillNineInTheMiddleLosesOnlyTheRunningEpisode) {
  const Protocol p = loadProtocol(proto);
  runSweep(p, dir.str("one"), {});
  // The CLI in its own process, killed with SIGKILL once its first episode is complete.
  const std::string out = dir.str("killed");
  const pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    execl(OCCAMVIEW_CLI, "occamview", "sweep", proto.c_str(), "-o", out.c_str(), "-q", static_cast<char*>(nullptr));
    _exit(127);
  }
  const auto first = fs::path(out) / expandGrid(p)[0].relativeDir(p);
  bool saw = false;
  for (int i = 0; i < 2400 && !saw; ++i) {  // ≤ 120 s
    saw = episodeComplete(first.string());
    if (!saw) usleep(50000);
  }
  kill(pid, SIGKILL);
  int status = 0;
  waitpid(pid, &status, 0);
  ASSERT_TRUE(saw) << "the first episode never finished";
  EXPECT_TRUE(WIFSIGNALED(status));
  const SweepSummary rest = runSweep(p, out, {});
  EXPECT_GE(rest.skipped, 1u);
  EXPECT_EQ(rest.skipped + rest.ran, 4u);
  for (const auto& e : expandGrid(p)) {
    const std::string rel = e.relativeDir(p);
    EXPECT_EQ(slurp(fs::path(out) / rel / "metrics.json"), slurp(fs::path(dir.str("one")) / rel / "metrics.json")) << rel;
    EXPECT_FALSE(fs::exists(fs::path(out) / (rel + ".partial")));
  }
}

TEST_F(SweepFixture, MpiRanksEqualOneProcess) {
#ifndef OCCAMVIEW_MPIEXEC
  GTEST_SKIP() << "built without MPI";
#else
  const Protocol p = loadProtocol(proto);
  runSweep(p, dir.str("one"), {});
  const std::string out = dir.str("mpi");
  const std::string cmd = std::string(OCCAMVIEW_MPIEXEC) + " --allow-run-as-root --oversubscribe -np 2 " + OCCAMVIEW_CLI +
                          " sweep " + proto + " -o " + out + " -q > " + dir.str("mpi.log") + " 2>&1";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << slurp(dir.str("mpi.log"));
  const std::string log = slurp(dir.str("mpi.log"));
  EXPECT_NE(log.find("shard 0/2"), std::string::npos) << log;
  EXPECT_NE(log.find("shard 1/2"), std::string::npos) << log;
  for (const auto& e : expandGrid(p)) {
    const std::string rel = e.relativeDir(p);
    EXPECT_EQ(slurp(fs::path(out) / rel / "metrics.json"), slurp(fs::path(dir.str("one")) / rel / "metrics.json")) << rel;
  }
#endif
}

TEST_F(SweepFixture, ReportCellsAreFilledAndEqualTheEpisodeFiles) {
  const Protocol p = loadProtocol(proto);
  runSweep(p, dir.str("res"), {});
  const ReportSummary r = writeReport({dir.str("res")}, dir.str("report"));
  EXPECT_EQ(r.episodes, 4u);
  ASSERT_FALSE(r.tables.empty());
  for (const auto& t : r.tables) {
    for (const auto& row : t.rows) {
      ASSERT_EQ(row.size(), t.header.size()) << t.id;
      for (const auto& cell : row) {
        EXPECT_FALSE(cell.empty()) << t.id;
        EXPECT_NE(cell, "n/a") << t.id;
      }
    }
    for (const char* ext : {".md", ".csv", ".tex"}) EXPECT_TRUE(fs::exists(dir.str("report/tables/" + t.id + ext)));
  }
  for (const auto& f : r.figures) EXPECT_GT(fs::file_size(dir.str("report/" + f)), 1000u) << f;
  EXPECT_TRUE(fs::exists(dir.str("report/figures/tiny_cr.svg")));
  EXPECT_TRUE(fs::exists(dir.str("report/index.html")));
  // The geometric C.R. at f12 in the main table is the mean of the two seeds' metrics.json values.
  double sum = 0;
  for (const char* s : {"s0", "s500"}) {
    const auto m = nlohmann::json::parse(slurp(fs::path(dir.str("res")) / "episodes/box/geometric" / s / "metrics.json"));
    sum += m["budgets"][1]["observable"]["completion_ratio_pct"].get<double>();
  }
  const Table* main = nullptr;
  for (const auto& t : r.tables)
    if (t.id == "main_tiny") main = &t;
  ASSERT_NE(main, nullptr);
  const std::string cell = main->rows[1][2];  // f12, C.R. geometric: "mean ± ci"
  std::ostringstream expect;
  expect.setf(std::ios::fixed);
  expect.precision(2);
  expect << sum / 2;
  EXPECT_EQ(cell.substr(0, cell.find(' ')), expect.str());
  // The behaviour table: planning steps per episode = the planning.jsonl lines before f12 (seed mean),
  // and every frame is on the box room's one level.
  const Table* beh = nullptr;
  for (const auto& t : r.tables)
    if (t.id == "behaviour_tiny") beh = &t;
  ASSERT_NE(beh, nullptr);
  ASSERT_EQ(beh->rows.size(), 2u);
  for (const auto& row : beh->rows) {
    double lines = 0;
    for (const char* s : {"s0", "s500"}) {
      std::ifstream in(fs::path(dir.str("res")) / "episodes/box" / row[1] / s / "planning.jsonl");
      for (std::string l; std::getline(in, l);)
        if (nlohmann::json::parse(l)["frame"].get<int>() < 12) lines += 0.5;
    }
    std::ostringstream want;
    want.setf(std::ios::fixed);
    want.precision(2);
    want << lines;
    EXPECT_EQ(row[2], want.str()) << row[1];
    EXPECT_EQ(row[10], "100.00") << row[1];
    EXPECT_EQ(row[9], "1.00 of 1") << row[1];
  }
  // Without --viewer the page says how to get them; with it, one viewer per (scene, seed), the
  // baseline's pane first, each linked from index.html.
  EXPECT_NE(slurp(dir.str("report/index.html")).find("report --viewer"), std::string::npos);
  std::ofstream(dir.str("bundle.js")) << "/* stand-in */\n";
  setenv("OCCAMVIEW_VIEWER_BUNDLE", dir.str("bundle.js").c_str(), 1);
  // The same report directory again: refused unless asked to replace it, then replaced.
  EXPECT_THROW(writeReport({dir.str("res")}, dir.str("report"), false, /*viewers=*/true), ConfigError);
  const ReportSummary v = writeReport({dir.str("res")}, dir.str("report"), false, /*viewers=*/true, /*overwrite=*/true);
  unsetenv("OCCAMVIEW_VIEWER_BUNDLE");
  ASSERT_EQ(v.viewers.size(), 2u);
  const std::string index = slurp(dir.str("report/index.html"));
  for (const auto& rel : v.viewers) {
    EXPECT_TRUE(fs::exists(dir.str("report/" + rel))) << rel;
    EXPECT_NE(index.find("href=\"" + rel + "\""), std::string::npos) << rel;
    const std::string data = slurp(fs::path(dir.str("report/" + rel)).parent_path() / "data" / "viewer_data.js");
    EXPECT_LT(data.find("\"method\":\"geometric\""), data.find("\"method\":\"occamview\"")) << rel;
  }
}

// A missing or corrupt metrics.json is an error, not a silently smaller seed set; allowed, the
// whole (scene, seed) pair is left out for every method and listed.
TEST_F(SweepFixture, ReportFailsOnIncompleteResultsUnlessAllowedThenPairsOnlyCompleteRuns) {
  const Protocol p = loadProtocol(proto);
  runSweep(p, dir.str("res"), {});
  const auto broken = fs::path(dir.str("res")) / "episodes/box" / p.methods[1].name / "s500" / "metrics.json";
  std::ofstream(broken, std::ios::trunc) << "{\"complete\": tru";
  try {
    writeReport({dir.str("res")}, dir.str("report"));
    ADD_FAILURE() << "a corrupt metrics.json was skipped silently";
  } catch (const NotFoundError& e) {
    EXPECT_NE(std::string(e.what()).find("s500"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("--allow-incomplete"), std::string::npos) << e.what();
  }
  const ReportSummary r = writeReport({dir.str("res")}, dir.str("report"), /*allow_incomplete=*/true);
  EXPECT_EQ(r.episodes, 2u);  // seed 0 of both methods; seed 500 of geometric left out with its pair
  ASSERT_EQ(r.skipped.size(), 1u);
  EXPECT_NE(r.skipped[0].find("geometric/s500"), std::string::npos) << r.skipped[0];
}

}  // namespace
}  // namespace occamview

namespace occamview {
namespace {

TEST_F(SweepFixture, SingleBudgetAblationTableIsFilledAndEqualsTheEpisodes) {
  // An ablation-style protocol (one budget, variants of one method) gets the per-method table.
  const std::string abl = dir.str("abl.yaml");
  std::ofstream(abl)
      << "name: tinyabl\nscenes:\n  - {name: box, dir: " << dir.str("box") << "}\n"
      << "budgets: [12]\nseeds: [0, 500]\nconfig:\n  eval: {gt_density_per_m2: 0, gt_points: 5000, render_views: 1}\n"
         "  save_maps: false\n  save_labels: true\n"
         "methods:\n  - name: geometric\n    config: {method: geometric}\n"
         "  - name: detected\n    config: {method: occamview, detection_every: 1, detect_along_path: true}\n"
         "  - name: gt-box\n    baseline: detected\n"
         "    config: {method: occamview, detection_every: 1, detect_along_path: true,"
         " occamview: {proxy_variant: gt-box}}\n";
  runSweep(loadProtocol(abl), dir.str("abl"), {});
  const ReportSummary r = writeReport({dir.str("abl")}, dir.str("abl_report"));
  const Table* table = nullptr;
  for (const auto& t : r.tables) {
    if (t.id == "ablation_tinyabl") table = &t;
    for (const auto& row : t.rows)
      for (const auto& cell : row) {
        EXPECT_FALSE(cell.empty()) << t.id;
        EXPECT_NE(cell, "n/a") << t.id;
      }
  }
  ASSERT_NE(table, nullptr);
  ASSERT_EQ(table->rows.size(), 3u);
  EXPECT_EQ(table->rows[0][0], "geometric");
  double sum = 0;
  for (const char* seed : {"s0", "s500"}) {
    const auto m = nlohmann::json::parse(slurp(fs::path(dir.str("abl")) / "episodes/box/geometric" / seed / "metrics.json"));
    sum += m["budgets"][0]["observable"]["completion_ratio_pct"].get<double>();
  }
  std::ostringstream expect;
  expect.setf(std::ios::fixed);
  expect.precision(2);
  expect << sum / 2;
  const std::string cell = table->rows[0][2];  // C.R. (%) of geometric: "mean ± ci"
  EXPECT_EQ(cell.substr(0, cell.find(' ')), expect.str());
  EXPECT_TRUE(fs::exists(dir.str("abl_report/tables/ablation_tinyabl.md")));
  // gt-box names `detected` as its own baseline: the statistics pair it against both, and the
  // explicit row's ΔC.R. is the difference of the two methods' seed means (one scene).
  const Table* stats = nullptr;
  for (const auto& t : r.tables)
    if (t.id == "stats_tinyabl") stats = &t;
  ASSERT_NE(stats, nullptr);
  ASSERT_EQ(stats->header[1], "against");
  ASSERT_EQ(stats->rows.size(), 3u);  // detected − geometric, gt-box − geometric, gt-box − detected
  EXPECT_EQ(stats->rows[2][0], "gt-box");
  EXPECT_EQ(stats->rows[2][1], "detected");
  auto crMean = [&](const char* method) {
    double s = 0;
    for (const char* seed : {"s0", "s500"}) {
      const auto m = nlohmann::json::parse(slurp(fs::path(dir.str("abl")) / "episodes/box" / method / seed / "metrics.json"));
      s += m["budgets"][0]["observable"]["completion_ratio_pct"].get<double>();
    }
    return s / 2;
  };
  const double d = crMean("gt-box") - crMean("detected");
  std::ostringstream want;
  want.setf(std::ios::fixed);
  want.precision(2);
  want << (d > 0 ? "+" : "") << d;
  EXPECT_EQ(stats->rows[2][4], want.str());  // method, against, budget, scenes, ΔC.R.
}

TEST_F(SweepFixture, ReuseTakesOnlyIdenticalEpisodesAndItsReportEqualsARunOne) {
  // Source: budgets 6 and 30, so it plans on past f6. Target: budget 6; `geometric` is the same
  // config, `noprune` differs only in occamview.prune (meaning-preserving), `tau0` in τ (must run).
  // The box room with a room whose floor is not the default level: the episode takes its floor levels
  // from the scene, so the reuse key must be the config as the episode records it.
  auto raised = [](Vec3f cube_min) {
    Scene s = makeBoxRoom(BoxRoomConfig{Vec3f(5.f, 4.f, 2.5f), true, cube_min, 0.6f});
    s.start_T_W_C = lookAt(Vec3f(1.0f, 1.0f, 1.4f), (Vec3f(3.3f, 1.8f, 0.3f) - Vec3f(1.0f, 1.0f, 1.4f)).normalized());
    RoomInfo room;
    room.name = "raised";
    room.polygon_W = {Vec2f(0.f, 0.f), Vec2f(5.f, 0.f), Vec2f(5.f, 4.f), Vec2f(0.f, 4.f)};
    room.floor_z_m = 0.1f;
    s.rooms.push_back(room);
    return s;
  };
  writeSceneDir(raised(Vec3f(3.f, 1.5f, 0.f)), dir.str("boxf"));
  const std::string cfg =
      "config:\n  eval: {gt_density_per_m2: 0, gt_points: 5000, render_views: 1}\n  save_maps: false\n  save_labels: true\n";
  const std::string src = dir.str("src.yaml");
  std::ofstream(src) << "name: tinysrc\nscenes:\n  - {name: box, dir: " << dir.str("boxf") << "}\nbudgets: [6, 30]\nseeds: [0]\n"
                     << cfg
                     << "methods:\n  - name: geometric\n    config: {method: geometric}\n"
                        "  - name: occamview\n    config: {method: occamview, detection_every: 1, detect_along_path: true}\n";
  runSweep(loadProtocol(src), dir.str("src"), {});
  int late_steps = 0;  // steps a run to f6 would not make, which the report must leave out
  for (const char* m : {"geometric", "occamview"}) {
    std::ifstream log(fs::path(dir.str("src")) / "episodes/box" / m / "s0/planning.jsonl");
    for (std::string line; std::getline(log, line);) late_steps += nlohmann::json::parse(line)["frame"].get<int>() + 1 >= 6;
  }
  ASSERT_GT(late_steps, 0);
  const std::string abl = dir.str("reuse.yaml");
  const std::string common = "budgets: [6]\nseeds: [0]\n" + cfg;
  std::ofstream(abl) << "name: tinyreuse\nscenes:\n  - {name: box, dir: " << dir.str("boxf") << "}\n"
                     << common
                     << "methods:\n  - name: geometric\n    config: {method: geometric}\n"
                        "  - name: noprune\n    config: {method: occamview, detection_every: 1, detect_along_path: true,"
                        " occamview: {prune: false}}\n"
                        "  - name: tau0\n    config: {method: occamview, detection_every: 1, detect_along_path: true,"
                        " occamview: {tau: 0.0}}\n";
  const Protocol p = loadProtocol(abl);
  SweepOptions with;
  with.reuse = {dir.str("src")};
  const SweepSummary r = runSweep(p, dir.str("reused"), with);
  EXPECT_EQ(r.reused, 2u);
  EXPECT_EQ(r.ran, 1u);
  EXPECT_EQ(runSweep(p, dir.str("reused"), with).skipped, 3u);  // published like any finished episode
  const SweepSummary f = runSweep(p, dir.str("fresh"), {});
  EXPECT_EQ(f.ran, 3u);
  for (const auto& e : expandGrid(p)) {
    const std::string rel = e.relativeDir(p);
    const bool reused = p.methods[e.method].name != "tau0";
    EXPECT_EQ(fs::exists(fs::path(dir.str("reused")) / rel / "reused_from.json"), reused) << rel;
    const auto a = nlohmann::json::parse(slurp(fs::path(dir.str("reused")) / rel / "metrics.json"));
    const auto b = nlohmann::json::parse(slurp(fs::path(dir.str("fresh")) / rel / "metrics.json"));
    nlohmann::json a6, b6;
    for (const auto& x : a["budgets"])
      if (x["budget"] == 6) a6 = x;
    for (const auto& x : b["budgets"])
      if (x["budget"] == 6) b6 = x;
    ASSERT_FALSE(b6.is_null()) << rel;
    EXPECT_EQ(a6, b6) << rel;  // the source also holds f12; f6 is what this grid reads
    if (reused) {
      EXPECT_EQ(a["budgets"].size(), 2u) << rel;
    }
  }
  // The report counts only the planning steps a run to f6 makes (the source planned on to f12): reused and fresh give the same
  // tables.
  const ReportSummary ra = writeReport({dir.str("reused")}, dir.str("report_reused"));
  const ReportSummary rb = writeReport({dir.str("fresh")}, dir.str("report_fresh"));
  ASSERT_EQ(ra.tables.size(), rb.tables.size());
  for (std::size_t i = 0; i < ra.tables.size(); ++i) EXPECT_EQ(ra.tables[i].rows, rb.tables[i].rows) << ra.tables[i].id;
  // Another scene (same config, other geometry) is never taken.
  writeSceneDir(raised(Vec3f(2.5f, 1.5f, 0.f)), dir.str("box2"));
  const std::string moved = dir.str("moved.yaml");
  std::ofstream(moved) << "name: tinymoved\nscenes:\n  - {name: box, dir: " << dir.str("box2") << "}\n"
                       << common << "methods:\n  - name: geometric\n    config: {method: geometric}\n";
  const SweepSummary m = runSweep(loadProtocol(moved), dir.str("moved"), with);
  EXPECT_EQ(m.reused, 0u);
  EXPECT_EQ(m.ran, 1u);
  // A directory that is not a sweep's is refused by name.
  SweepOptions bad;
  bad.reuse = {dir.str("box")};
  EXPECT_THROW(runSweep(p, dir.str("bad"), bad), NotFoundError);
}

TEST_F(SweepFixture, DetectCommandReportsTheOracleBoxOfTheCube) {
  // The start pose looks at the cube: the oracle sees one object, detections.jsonl holds its box
  // and a boxes PNG is written; a missing --poses file is an error naming it.
  const std::string out = dir.str("det");
  const std::string cmd =
      std::string(OCCAMVIEW_CLI) + " detect --scene " + dir.str("box") + " -o " + out + " > " + dir.str("det.log") + " 2>&1";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << slurp(dir.str("det.log"));
  const auto j = nlohmann::json::parse(slurp(out + "/detections.jsonl"));
  ASSERT_EQ(j["detections"].size(), 1u) << j.dump();
  const auto box = j["detections"][0]["box"];
  EXPECT_LT(box[0].get<double>(), box[2].get<double>());
  EXPECT_LT(box[1].get<double>(), box[3].get<double>());
  EXPECT_GT(j["detections"][0]["score"].get<double>(), 0.25);
  EXPECT_TRUE(fs::exists(out + "/boxes_00000.png"));
  EXPECT_NE(slurp(dir.str("det.log")).find("1 detections"), std::string::npos) << slurp(dir.str("det.log"));
  const std::string bad = std::string(OCCAMVIEW_CLI) + " detect --scene " + dir.str("box") + " --poses " + dir.str("none.txt") +
                          " -o " + out + " > " + dir.str("bad.log") + " 2>&1";
  EXPECT_NE(std::system(bad.c_str()), 0);
  EXPECT_NE(slurp(dir.str("bad.log")).find("none.txt"), std::string::npos) << slurp(dir.str("bad.log"));
}

}  // namespace
}  // namespace occamview
