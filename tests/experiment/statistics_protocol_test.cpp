// Statistics against hand-computed values; protocols; the sweep's resume and shards; the report's
// numbers against the episode files.

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>

#include "occamview/core/error.h"
#include "occamview/experiment/floor_analysis.h"
#include "occamview/experiment/protocol.h"
#include "occamview/experiment/report.h"
#include "occamview/experiment/statistics.h"
#include "occamview/experiment/sweep.h"
#include "occamview/scene/primitives.h"
#include "occamview/scene/scene_io.h"
#include "report_data.h"
#include "test_utils.h"

namespace occamview {
namespace {

namespace fs = std::filesystem;

using test::slurp;

TEST(Statistics, WilcoxonExactByHand) {
  // All five differences positive: only the all-positive and all-negative patterns are as extreme.
  EXPECT_NEAR(wilcoxonSignedRankP({1, 2, 3, 4, 5}), 2.0 / 32.0, 1e-12);
  // Ranks 1..4 with the smallest negative: W− = 1; patterns with min(W+, W−) ≤ 1: 4 of 16.
  EXPECT_NEAR(wilcoxonSignedRankP({-0.1, 0.2, 0.3, 0.4}), 4.0 / 16.0, 1e-12);
  // Symmetric: p = 1; zeros are dropped; nothing left: 1.
  EXPECT_NEAR(wilcoxonSignedRankP({-1, 1}), 1.0, 1e-12);
  EXPECT_NEAR(wilcoxonSignedRankP({0, 0, 1, 2, 3, 4, 5}), 2.0 / 32.0, 1e-12);
  EXPECT_EQ(wilcoxonSignedRankP({0, 0}), 1.0);
  // The normal approximation above 20 agrees with the exact value's order of magnitude.
  std::vector<double> many;
  for (int i = 1; i <= 25; ++i) many.push_back(i % 5 == 0 ? -i : i);
  const double p = wilcoxonSignedRankP(many);
  EXPECT_GT(p, 0.0);
  EXPECT_LT(p, 0.05);
}

TEST(Statistics, MeansIntervalsAndBootstrap) {
  EXPECT_DOUBLE_EQ(mean({1, 2, 3, 6}), 3.0);
  // sd of {1, 2, 3, 6} = sqrt(14/3); half-width = t(3) · sd / 2.
  EXPECT_NEAR(ci95HalfWidth({1, 2, 3, 6}), 3.182 * std::sqrt(14.0 / 3.0) / 2.0, 1e-9);
  EXPECT_EQ(ci95HalfWidth({5}), 0.0);
  const Interval c = bootstrapMeanCi({2, 2, 2});
  EXPECT_DOUBLE_EQ(c.lo, 2.0);
  EXPECT_DOUBLE_EQ(c.hi, 2.0);
  const std::vector<double> x = {1, 2, 3, 4, 5, 6, 7, 8};
  const Interval b = bootstrapMeanCi(x, 5000, 3), b2 = bootstrapMeanCi(x, 5000, 3);
  EXPECT_EQ(b.lo, b2.lo);
  EXPECT_LT(b.lo, 4.5);
  EXPECT_GT(b.hi, 4.5);
  EXPECT_GT(b.lo, 2.5);
  EXPECT_LT(b.hi, 6.5);
}

TEST(Protocol, BadFilesNameTheKey) {
  test::TempDir dir;
  auto expectBad = [&](const std::string& text, const std::string& needle) {
    const std::string p = dir.str("p.yaml");
    std::ofstream(p) << text;
    try {
      loadProtocol(p);
      ADD_FAILURE() << text;
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
    }
  };
  const std::string ok = "name: x\nscenes: [{name: a, home: Studio}]\nbudgets: [40]\nseeds: [0]\n";
  expectBad(ok + "methods: [{name: g, config: {method: geometric}}]\nextra: 1\n", "extra");
  expectBad(ok + "methods: [{name: g, config: {mapper: {iteratons: 3}}}]\n", "mapper.iteratons");
  expectBad(ok + "methods: [{name: g}, {name: g}]\n", "'g' twice");
  expectBad(ok + "methods: [{name: g}, {name: o, baseline: h}]\n", "methods.o.baseline: 'h'");
  expectBad(ok + "methods: [{name: g}, {name: o, baseline: o}]\n", "methods.o.baseline: 'o'");
  expectBad("name: x\nscenes: [{name: a}]\nbudgets: [40]\nseeds: [0]\nmethods: [{name: g}]\n", "exactly one of home, dir");
  // Names become directories of the results: nothing that leaves them.
  expectBad("name: x\nscenes: [{name: ../../etc, home: Studio}]\nbudgets: [40]\nseeds: [0]\nmethods: [{name: g}]\n",
            "name '../../etc' may hold only");
  expectBad(ok + "methods: [{name: a/b}]\n", "name 'a/b' may hold only");
  expectBad(ok + "methods: [{name: .hidden}]\n", "name '.hidden'");
  expectBad("name: x\nscenes: [{name: a, home: Studio}]\nbudgets: [40]\nseeds: [0, 1, 0]\nmethods: [{name: g}]\n",
            "seeds: 0 twice");
  expectBad(ok + "methods: [{name: g}]\nmethods: [{name: h}]\n", "line 6: duplicate key 'methods'");
  expectBad(ok + "methods: [{name: g}]\nkind: sideways\n", "kind: 'sideways' is not main or ablation");
  expectBad(ok + "methods: [{name: g}]\nbaseline: h\n", "baseline: 'h' is not one of the methods");
  // Every shipped protocol parses and validates.
  for (const auto& e : fs::directory_iterator(fs::path(OCCAMVIEW_SOURCE_DIR) / "protocols")) {
    const Protocol p = loadProtocol(e.path().string());
    EXPECT_FALSE(expandGrid(p).empty()) << e.path();
    // What the report makes of it is said by the protocol: every ablation protocol says so.
    if (p.name.rfind("ablation", 0) == 0) {
      EXPECT_EQ(p.kind, Protocol::Kind::kAblation) << e.path();
    }
  }
}

// The report's baseline and kind come from the protocol's fields, with defaults by shape.
TEST(Protocol, BaselineAndKindAreFieldsWithDefaults) {
  test::TempDir dir;
  auto load = [&](const std::string& text) {
    const std::string p = dir.str("p.yaml");
    std::ofstream(p) << text;
    return loadProtocol(p);
  };
  const std::string head = "name: x\nscenes: [{name: a, home: Studio}]\nseeds: [0]\n";
  const std::string methods = "methods: [{name: random, config: {method: random}}, {name: geometric}]\n";
  const Protocol one = load(head + "budgets: [40]\n" + methods);
  EXPECT_EQ(one.baseline, "random");  // the first method, whatever the others are called
  EXPECT_EQ(one.kind, Protocol::Kind::kAblation);
  const Protocol many = load(head + "budgets: [40, 80]\n" + methods);
  EXPECT_EQ(many.kind, Protocol::Kind::kMain);
  const Protocol said = load(head + "budgets: [40, 80]\n" + methods + "baseline: geometric\nkind: ablation\n");
  EXPECT_EQ(said.baseline, "geometric");
  EXPECT_EQ(said.kind, Protocol::Kind::kAblation);
}

TEST(Sweep, ShardTextIsIOverNWithIBelowN) {
  int i = -1, n = -1;
  parseShard("3/4", i, n);
  EXPECT_EQ(i, 3);
  EXPECT_EQ(n, 4);
  parseShard("0/1", i, n);
  EXPECT_EQ(n, 1);
  for (const char* bad : {"0/0", "5/4", "4/4", "-1/2", "1/-2", "1/2/3", "1/", "/2", "a/b", "1 /2", "", "12", "1/99999999999"}) {
    EXPECT_THROW(parseShard(bad, i, n), ConfigError) << bad;
  }
}

TEST(StepCounts, OnlyTheStepsBeforeEachBudgetByHand) {
  // A step at frame t plans the frames after t: it shapes budget b while t + 1 < b.
  using report_detail::StepRecord;
  const double none = std::numeric_limits<double>::quiet_NaN();
  auto episode = [](const std::string& method, std::vector<StepRecord> steps) {
    report_detail::EpisodeRecord r;
    r.method = method;
    r.steps = std::move(steps);
    return r;
  };
  report_detail::ResultSet rs;
  rs.episodes = {episode("ov", {{0, true, 3}, {12, false, 1}, {39, true, 2}, {70, false, 4}}),
                 episode("ov", {{0, false, 1}, {38, true, 5}}), episode("geo", {{0, false, none}, {20, false, none}})};
  const auto at40 = report_detail::countSteps(rs, "ov", 40);
  EXPECT_EQ(at40.episodes, 2);
  EXPECT_EQ(at40.steps, 4);  // frames 0, 12, 0, 38; frame 39 shapes f41 on
  EXPECT_EQ(at40.changed, 2);
  EXPECT_EQ(at40.floor_n, 4);
  EXPECT_DOUBLE_EQ(at40.floor_sum, 3 + 1 + 1 + 5);
  const auto at41 = report_detail::countSteps(rs, "ov", 41);
  EXPECT_EQ(at41.steps, 5);
  EXPECT_EQ(at41.changed, 3);
  const auto at200 = report_detail::countSteps(rs, "ov", 200);
  EXPECT_EQ(at200.steps, 6);
  EXPECT_DOUBLE_EQ(at200.floor_sum, 16);
  EXPECT_EQ(report_detail::countSteps(rs, "ov", 1).steps, 0);
  const auto geo = report_detail::countSteps(rs, "geo", 200);
  EXPECT_EQ(geo.steps, 2);
  EXPECT_EQ(geo.floor_n, 0) << "no geo-floor: no floor size";
  EXPECT_EQ(report_detail::countSteps(rs, "absent", 200).episodes, 0);
}

TEST(CreditedObjects, PairsAndDifferencesByHand) {
  // Two seeds of one scene. Seed 0: object 4 credited at two steps, object 7 never; seed 1:
  // object 4 credited once, object 9 credited but absent from the baseline's metrics (no pair).
  test::TempDir dir;
  auto episode = [&](const std::string& method, std::uint64_t seed, std::map<std::int32_t, double> comp,
                     const std::vector<std::vector<int>>& credit) {
    report_detail::EpisodeRecord r;
    r.scene = "room";
    r.method = method;
    r.seed = seed;
    r.dir = dir.str(method + std::to_string(seed));
    fs::create_directories(r.dir);
    std::ofstream log(fs::path(r.dir) / "planning.jsonl");
    for (const auto& ids : credit) {
      nlohmann::json c = nlohmann::json::array();
      for (int id : ids) c.push_back({{"object", 0}, {"label", "x"}, {"instances", {id}}, {"voxels", 3}, {"ac", 2.7}});
      log << nlohmann::json{{"frame", 0}, {"credit", c}}.dump() << "\n";
    }
    log << nlohmann::json{{"frame", 9}}.dump() << "\n";  // a step without credit
    BudgetRecord b;
    b.budget = 160;
    for (const auto& [id, cm] : comp) {
      InstanceMetrics im{id == 7 ? "lamp" : "chair", {}};
      im.points.completion_cm = cm;
      im.points.completion_ratio_pct = 10 * cm;
      im.points.gt_points = 100;
      b.metrics.objects_by_instance[id] = im;
    }
    r.metrics.budgets.push_back(b);
    return r;
  };
  report_detail::ResultSet rs;
  rs.episodes = {episode("geometric", 0, {{4, 5.0}, {7, 2.0}}, {}), episode("occamview", 0, {{4, 3.0}, {7, 2.5}}, {{4}, {4}}),
                 episode("geometric", 1, {{4, 6.0}}, {}), episode("occamview", 1, {{4, 5.5}, {9, 1.0}}, {{4, 9}})};
  std::vector<Table> tables;
  std::vector<std::string> figures;
  report_detail::creditedObjectTables(rs, "s", "geometric", {"occamview"}, 160, dir.str("fig"), tables, figures);
  ASSERT_EQ(tables.size(), 2u);
  const Table& sum = tables[0];
  ASSERT_EQ(sum.id, "objcredit_summary_s_f160");
  ASSERT_GE(sum.rows.size(), 2u);
  // credited: object 4 at both seeds, Δ = (3 − 5 + 5.5 − 6) / 2 = −1.25 cm, ΔC.R. −12.5 points.
  EXPECT_EQ(sum.rows[0][1], "credited");
  EXPECT_EQ(sum.rows[0][2], "2");
  EXPECT_EQ(sum.rows[0][3], "5.50");
  EXPECT_EQ(sum.rows[0][4], "4.25");
  EXPECT_EQ(sum.rows[0][5], "-1.25");
  EXPECT_EQ(sum.rows[0][8], "-12.50");
  // never credited: object 7 at seed 0, Δ = +0.5.
  EXPECT_EQ(sum.rows[1][1], "never credited");
  EXPECT_EQ(sum.rows[1][2], "1");
  EXPECT_EQ(sum.rows[1][5], "+0.50");
  const Table& per = tables[1];
  ASSERT_EQ(per.id, "objcredit_s_f160");
  ASSERT_EQ(per.rows.size(), 1u);
  EXPECT_EQ(per.rows[0][1], "room");
  EXPECT_EQ(per.rows[0][2], "4");
  EXPECT_EQ(per.rows[0][3], "chair");
  EXPECT_EQ(per.rows[0][4], "2");  // seeds
  EXPECT_EQ(per.rows[0][5], "3");  // steps credited: 2 + 1
  EXPECT_EQ(per.rows[0][8], "-1.25");
  EXPECT_TRUE(figures.empty()) << "no coverage labels, no figure";
}

}  // namespace
}  // namespace occamview

namespace occamview {
namespace {

// The floor analysis of planning.jsonl by hand: two steps with a floor, one without a selection.
// Step 1: best IG_geo 0.02 (count 100), 2nd 0.018 (count 100: the whole gap from distance),
// 3rd 0.01 (50), 5th 0.004 (20); floor 2. Step 2: 2nd at half the best by count alone; floor 1.
TEST(FloorAnalysis, RatiosCountsAndTheDistanceShareByHand) {
  test::TempDir dir;
  const std::string f = dir.str("planning.jsonl");
  std::ofstream(f)
      << R"({"frame": 0, "status": "look_around"})"
         "\n"
      << R"({"frame": 10, "selection": {"floor_size": 2.0}, "chosen": {"reason": "geometric"}, "top_ig_geo": [)"
         R"({"ig": 100, "ig_geo": 0.02}, {"ig": 100, "ig_geo": 0.018}, {"ig": 50, "ig_geo": 0.01},)"
         R"({"ig": 30, "ig_geo": 0.006}, {"ig": 20, "ig_geo": 0.004}]})"
         "\n"
      << R"({"frame": 20, "selection": {"floor_size": 1.0}, "top_ig_geo": [{"ig": 80, "ig_geo": 0.04}, {"ig": 40, "ig_geo": 0.02}]})"
         "\n";
  const auto steps = readFloorSteps(f);
  ASSERT_EQ(steps.size(), 2u);
  EXPECT_DOUBLE_EQ(steps[0].ratio[0], 0.9);
  EXPECT_DOUBLE_EQ(steps[0].count_ratio[0], 1.0);
  EXPECT_DOUBLE_EQ(steps[0].ratio[2], 0.2);
  EXPECT_EQ(steps[0].reason, "geometric");
  EXPECT_TRUE(std::isnan(steps[1].ratio[1]));  // no 3rd candidate
  const FloorSummary s = summariseFloor(steps);
  EXPECT_DOUBLE_EQ(s.mean_floor, 1.5);
  EXPECT_DOUBLE_EQ(s.share_floor_one, 50.0);
  EXPECT_DOUBLE_EQ(s.median_ratio[0], 0.7);  // (0.9 + 0.5) / 2
  // Distance shares: step 1 all of the gap (1), step 2 none (0): median 0.5.
  EXPECT_NEAR(s.median_distance_share, 0.5, 1e-12);
}
}  // namespace
}  // namespace occamview
