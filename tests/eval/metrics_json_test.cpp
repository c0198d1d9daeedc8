#include "occamview/eval/metrics_json.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "occamview/core/error.h"

namespace occamview {
namespace {

PointMetrics randomPoint(std::mt19937_64& rng, bool nan_accuracy) {
  std::uniform_real_distribution<double> u(0.0, 100.0);
  PointMetrics p;
  p.gt_points = rng() % 100000;
  p.accuracy_cm = nan_accuracy ? std::nan("") : u(rng);
  p.accuracy_samples_cm = u(rng);
  p.completion_cm = u(rng);
  p.completion_ratio_pct = u(rng);
  return p;
}

RunMetrics randomRun(std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  RunMetrics r;
  r.scene = "scene_" + std::to_string(seed);
  r.method = seed % 2 ? "occamview" : "geometric";
  r.seed = rng();
  r.complete = seed % 3 != 0;
  for (int b = 40; b <= 40 * static_cast<int>(1 + seed % 5); b += 40) {
    BudgetRecord e;
    e.budget = b;
    e.frames = b;
    e.travelled_m = std::ldexp(static_cast<double>(rng() >> 11), -45);
    e.turned_deg = std::ldexp(static_cast<double>(rng() >> 11), -40);
    e.planning_steps = static_cast<int>(rng() % 30);
    e.metrics.gaussians = rng() % 200000;
    e.metrics.recon_points = rng() % 200000;
    e.metrics.all = randomPoint(rng, false);
    e.metrics.observable = randomPoint(rng, b == 40);  // an empty map: NaN accuracy
    e.metrics.objects_all = randomPoint(rng, false);
    e.metrics.objects_observable = randomPoint(rng, false);
    e.metrics.objects_by_class["chair"] = randomPoint(rng, false);
    e.metrics.objects_by_class["dining table"] = randomPoint(rng, false);
    e.metrics.objects_by_instance[3] = {"chair", randomPoint(rng, false)};
    e.metrics.objects_by_instance[12] = {"dining table", randomPoint(rng, false)};
    e.metrics.render_views = 10;
    e.metrics.psnr_db = b == 40 ? std::nan("") : 20.0 + static_cast<double>(rng() % 1000) / 77.0;
    e.metrics.ssim = 0.5;
    e.metrics.depth_l1_cm = std::nan("");
    r.budgets.push_back(e);
  }
  return r;
}

bool sameNumber(double a, double b) { return (std::isnan(a) && std::isnan(b)) || a == b; }

// The object groups store no accuracy: it reads back as NaN.
void expectSamePoint(const PointMetrics& a, const PointMetrics& b, bool accuracy = true) {
  EXPECT_EQ(a.gt_points, b.gt_points);
  EXPECT_TRUE(sameNumber(accuracy ? a.accuracy_cm : std::nan(""), b.accuracy_cm));
  EXPECT_TRUE(sameNumber(accuracy ? a.accuracy_samples_cm : std::nan(""), b.accuracy_samples_cm));
  EXPECT_TRUE(sameNumber(a.completion_cm, b.completion_cm));
  EXPECT_TRUE(sameNumber(a.completion_ratio_pct, b.completion_ratio_pct));
}

TEST(MetricsJson, WriteReadWriteIsTheSameTextAndTheSameValues) {
  for (std::uint64_t seed = 0; seed < 20; ++seed) {
    const RunMetrics r = randomRun(seed);
    const std::string text = runMetricsJson(r);
    const RunMetrics back = parseRunMetrics(text, "metrics.json");
    EXPECT_EQ(runMetricsJson(back), text) << seed;
    EXPECT_EQ(back.scene, r.scene);
    EXPECT_EQ(back.method, r.method);
    EXPECT_EQ(back.seed, r.seed);
    EXPECT_EQ(back.complete, r.complete);
    ASSERT_EQ(back.budgets.size(), r.budgets.size());
    for (std::size_t i = 0; i < r.budgets.size(); ++i) {
      const BudgetRecord &a = r.budgets[i], &b = back.budgets[i];
      EXPECT_EQ(a.budget, b.budget);
      EXPECT_EQ(a.frames, b.frames);
      EXPECT_EQ(a.travelled_m, b.travelled_m);  // shortest round-trip text: exact
      EXPECT_EQ(a.turned_deg, b.turned_deg);
      EXPECT_EQ(a.planning_steps, b.planning_steps);
      EXPECT_EQ(a.metrics.gaussians, b.metrics.gaussians);
      expectSamePoint(a.metrics.observable, b.metrics.observable);
      expectSamePoint(a.metrics.all, b.metrics.all);
      ASSERT_EQ(b.metrics.objects_by_class.size(), 2u);
      expectSamePoint(a.metrics.objects_observable, b.metrics.objects_observable, false);
      expectSamePoint(a.metrics.objects_by_class.at("chair"), b.metrics.objects_by_class.at("chair"), false);
      ASSERT_EQ(b.metrics.objects_by_instance.size(), 2u);
      EXPECT_EQ(b.metrics.objects_by_instance.at(12).class_name, "dining table");
      expectSamePoint(a.metrics.objects_by_instance.at(3).points, b.metrics.objects_by_instance.at(3).points, false);
      EXPECT_TRUE(sameNumber(a.metrics.psnr_db, b.metrics.psnr_db));
      EXPECT_TRUE(std::isnan(b.metrics.depth_l1_cm));  // written as null, read as NaN
      EXPECT_EQ(b.metrics.render_views, 10);
      EXPECT_EQ(r.at(a.budget), &a);
    }
    EXPECT_EQ(r.at(7), nullptr);
  }
}

TEST(MetricsJson, ObjectGroupsHaveNoAccuracyAndNaNIsNull) {
  RunMetrics r = randomRun(4);
  const nlohmann::json j = nlohmann::json::parse(runMetricsJson(r));
  const auto& b = j["budgets"][0];
  EXPECT_TRUE(b["observable"]["accuracy_cm"].is_null());
  EXPECT_TRUE(b["all"]["accuracy_cm"].is_number());
  EXPECT_FALSE(b["object_observable"].contains("accuracy_cm"));
  EXPECT_TRUE(b["render"]["depth_l1_cm"].is_null());
  EXPECT_EQ(b["object_observable_by_class"].size(), 2u);
}

TEST(MetricsJson, BadInputNamesTheFileAndTheField) {
  auto message = [](const std::string& text) {
    try {
      parseRunMetrics(text, "runs/x/metrics.json");
    } catch (const FormatError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(message("[1, 2]").find("runs/x/metrics.json: not a JSON object"), std::string::npos);
  EXPECT_NE(message("{\"scene\": \"a\"}").find("budgets: not a list"), std::string::npos);
  EXPECT_NE(message("{\"budgets\": [{\"budget\": 40, \"observable\": {\"completion_cm\": \"x\"}}]}")
                .find("budgets[0].observable.completion_cm: not a number"),
            std::string::npos);
  EXPECT_NE(message("{\"budgets\": [{\"frames\": 3}]}").find("budgets[0].budget: missing"), std::string::npos);
  EXPECT_NE(message("{\"budgets\": [{\"budget\": 40, \"gaussians\": -2}]}").find("budgets[0].gaussians: not a count"),
            std::string::npos);
  EXPECT_NE(message("{\"scene\": 3, \"budgets\": []}").find("wrong type"), std::string::npos);
  EXPECT_NE(message("not json").find("not a JSON object"), std::string::npos);
  EXPECT_NE(message("{\"budgets\": [{\"budget\": 40, \"object_observable_by_instance\": {\"x7\": {\"class\": \"a\"}}}]}")
                .find("budgets[0].object_observable_by_instance.x7: the key is not an instance id"),
            std::string::npos);
  EXPECT_NE(message("{\"budgets\": [{\"budget\": 40, \"object_observable_by_instance\": {\"7\": {}}}]}")
                .find("object_observable_by_instance.7.class: not a string"),
            std::string::npos);
  EXPECT_THROW(readRunMetrics("/nonexistent/run"), IoError);
}

}  // namespace
}  // namespace occamview
