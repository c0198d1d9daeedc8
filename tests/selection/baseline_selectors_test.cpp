// The baseline selectors random, nearest and ac-only, made through the selector registry (the
// only way the episode makes them), against slow definitions on random inputs; and the
// registries' names and errors.

#include <gtest/gtest.h>

#include <algorithm>
#include <map>
#include <random>

#include "occamview/objects/detector_registry.h"
#include "occamview/objects/proxy_localisation.h"
#include "occamview/planning/planner_registry.h"
#include "occamview/selection/selector_registry.h"
#include "selection/random_scenes.h"

namespace occamview {
namespace {

// Random pools: four IG_geo levels, so that ties happen.
std::vector<Candidate> randomPool(std::mt19937_64& rng, int n) { return test::randomCandidates(rng, n, 4); }

TEST(SelectorRegistry, ListsEveryBuiltInAndRejectsUnknownNames) {
  const auto names = selectorRegistry().names();
  for (const char* n : {"geometric", "occamview", "random", "nearest", "ac-only"})
    EXPECT_NE(std::find(names.begin(), names.end(), n), names.end()) << n;
  for (const auto& n : names) EXPECT_EQ(selectorRegistry().create(n, SelectorSetup{})->name(), n);
  try {
    selectorRegistry().create("bogus", SelectorSetup{});
    FAIL() << "no error";
  } catch (const ConfigError& e) {
    EXPECT_EQ(std::string(e.what()), "method: 'bogus' is not a known selector (" + selectorRegistry().namesText() + ")");
  }
  EXPECT_FALSE(selectorRegistry().create("geometric", {})->needsObjectMemory());
  EXPECT_FALSE(selectorRegistry().create("random", {})->needsObjectMemory());
  EXPECT_FALSE(selectorRegistry().create("nearest", {})->needsObjectMemory());
  EXPECT_TRUE(selectorRegistry().create("occamview", {})->needsObjectMemory());
  EXPECT_TRUE(selectorRegistry().create("ac-only", {})->needsObjectMemory());
}

TEST(OtherRegistries, NamesAndErrors) {
  EXPECT_EQ(plannerRegistry().namesText(), "rrt | astar");
  EXPECT_EQ(detectorRegistry().namesText(), "oracle | yolox | yolov8 | external | segments | union");
  EXPECT_EQ(proxyLocalisationRegistry().namesText(), "detected | random-center | gt-box");
  EXPECT_THROW(detectorRegistry().check("yolo9"), ConfigError);
  try {
    proxyLocalisationRegistry().check("box");
    FAIL() << "no error";
  } catch (const ConfigError& e) {
    EXPECT_EQ(std::string(e.what()), "occamview.proxy_variant: 'box' is not one of detected | random-center | gt-box");
  }
  // A detector that needs a setting says which.
  DetectorSetup d;
  EXPECT_THROW(detectorRegistry().create("yolox", d), ConfigError);
  EXPECT_THROW(detectorRegistry().create("external", d), ConfigError);
  EXPECT_EQ(detectorRegistry().create("oracle", d)->name(), "oracle");
}

TEST(RandomSelector, UniformOverThePoolAndTheSameForTheSameSeed) {
  const OccupancyGrid grid(Aabb{Vec3f::Zero(), Vec3f(2.f, 2.f, 2.f)}, OccupancyGridConfig{});
  const PinholeCamera cam;
  const SelectionContext ctx{grid, cam};
  std::mt19937_64 rng(3);
  const std::vector<Candidate> pool = randomPool(rng, 7);
  auto draws = [&](std::uint64_t seed, int n) {
    SelectorSetup s;
    s.seed = seed;
    auto sel = selectorRegistry().create("random", s);
    std::vector<std::size_t> out;
    for (int i = 0; i < n; ++i) {
      const Selection r = sel->select(ctx, pool);
      EXPECT_LT(r.index, pool.size());
      EXPECT_EQ(r.reason, SelectionReason::kRandom);
      out.push_back(r.index);
    }
    return out;
  };
  const auto a = draws(11, 7000), b = draws(11, 7000), c = draws(12, 7000);
  EXPECT_EQ(a, b);
  EXPECT_NE(a, c);
  // Each of the 7 candidates about 1000 times: a chi-square test at 6 degrees of freedom (the
  // 0.999 quantile is 22.46; the draws are fixed by the seed, so this cannot flake).
  std::vector<int> count(pool.size(), 0);
  for (auto i : a) ++count[i];
  double chi2 = 0;
  for (int k : count) chi2 += (k - 1000.0) * (k - 1000.0) / 1000.0;
  EXPECT_LT(chi2, 22.46);
}

TEST(NearestSelector, ClosestPositionTiesByLowerIndex) {
  const OccupancyGrid grid(Aabb{Vec3f::Zero(), Vec3f(2.f, 2.f, 2.f)}, OccupancyGridConfig{});
  const PinholeCamera cam;
  std::mt19937_64 rng(9);
  std::uniform_real_distribution<double> u(0, 1);
  auto sel = selectorRegistry().create("nearest", SelectorSetup{});
  for (int trial = 0; trial < 200; ++trial) {
    std::vector<Candidate> pool = randomPool(rng, 1 + static_cast<int>(rng() % 20));
    if (trial % 4 == 0 && pool.size() > 2) pool[pool.size() - 1].T_W_C = pool[1].T_W_C;  // a tie
    const Vec3f here(static_cast<float>(2 * u(rng)), static_cast<float>(2 * u(rng)), static_cast<float>(2 * u(rng)));
    Pose current = Pose::Identity();
    current.translation() = here;
    const SelectionContext ctx{grid, cam, nullptr, current, trial};
    std::size_t want = 0;  // slow definition: the lowest index among the minimal distances
    for (std::size_t i = 0; i < pool.size(); ++i) {
      const double di = (pool[i].T_W_C.translation().cast<double>() - here.cast<double>()).norm();
      const double dw = (pool[want].T_W_C.translation().cast<double>() - here.cast<double>()).norm();
      if (di < dw) want = i;
    }
    const Selection s = sel->select(ctx, pool);
    EXPECT_EQ(s.index, want) << trial;
    EXPECT_EQ(s.reason, SelectionReason::kNearest);
  }
}

TEST(AcOnlySelector, ArgmaxOfAcOverThePoolWithOccamViewsFallbacks) {
  std::mt19937_64 rng(21);
  std::uniform_real_distribution<double> u(0, 1);
  const PinholeCamera cam;
  OccupancyGrid grid(Aabb{Vec3f::Zero(), Vec3f(2.f, 2.f, 2.f)}, OccupancyGridConfig{});
  OccamViewConfig cfg;
  SelectorSetup setup;
  setup.occamview = cfg;
  auto sel = selectorRegistry().create("ac-only", setup);
  // No memory, or an empty one: the geometric choice.
  std::vector<Candidate> pool = randomPool(rng, 6);
  const SelectionContext none{grid, cam};
  Selection s = sel->select(none, pool);
  EXPECT_EQ(s.reason, SelectionReason::kFallback);
  EXPECT_EQ(s.note, "memory_empty");
  EXPECT_EQ(s.index, argmaxGeoGain(pool));
  int object_choices = 0;
  for (int trial = 0; trial < 40; ++trial) {
    test::randomLabels(grid, rng, 0.6, 0.99);
    std::vector<ObjectEntry> objs(1 + rng() % 3);
    for (auto& o : objs) {
      o = test::randomBox(rng);
      o.weight = trial % 5 == 4 ? 0.1 : 0.5 + 0.5 * u(rng);  // every fifth trial: none confident
    }
    ObjectMemory mem;
    mem.setObjects(objs);
    pool = randomPool(rng, 2 + static_cast<int>(rng() % 12));
    const SelectionContext ctx{grid, cam, &mem, Pose::Identity(), trial};
    s = sel->select(ctx, pool);
    // Slow definition: the brute-force AC of every candidate, its first maximum.
    const auto proxies = extractProxies(mem, grid, cfg.proxy);
    const std::vector<double> ac = proxyCoverageReference(proxies, grid, cam, pool, cfg);
    const std::size_t best = static_cast<std::size_t>(std::max_element(ac.begin(), ac.end()) - ac.begin());
    if (trial % 5 == 4) {
      EXPECT_EQ(s.note, "no_proxy_voxels") << trial;
      EXPECT_EQ(s.index, argmaxGeoGain(pool));
    } else if (ac[best] == 0) {
      EXPECT_EQ(s.note, "zero_coverage") << trial;
      EXPECT_EQ(s.index, argmaxGeoGain(pool));
    } else {
      EXPECT_EQ(s.index, best) << trial;
      EXPECT_NE(s.reason, SelectionReason::kFallback);
      ASSERT_EQ(sel->diagnostics().candidate_ac.size(), pool.size());
      for (std::size_t i = 0; i < pool.size(); ++i)
        EXPECT_NEAR(sel->diagnostics().candidate_ac[i], ac[i], 1e-9 * (1 + ac[i])) << trial;
      object_choices += s.index != argmaxGeoGain(pool);
    }
  }
  EXPECT_GT(object_choices, 3);  // the test exercises choices that differ from the geometric one
}

}  // namespace
}  // namespace occamview
