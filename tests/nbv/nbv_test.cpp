// Candidate pool, information gain and the geometric selector.

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "occamview/core/error.h"
#include "occamview/nbv/candidate_pool.h"
#include "occamview/nbv/info_gain.h"
#include "occamview/selection/view_selector.h"

namespace occamview {
namespace {

TEST(Fibonacci, UnitEvenAndNeverVertical) {
  for (int n : {5, 15, 40}) {
    const auto d = fibonacciDirections(n);
    ASSERT_EQ(static_cast<int>(d.size()), n);
    Vec3d mean = Vec3d::Zero();
    double min_angle = 10;
    for (int i = 0; i < n; ++i) {
      EXPECT_NEAR(d[static_cast<std::size_t>(i)].norm(), 1.0, 1e-12);
      EXPECT_NEAR(d[static_cast<std::size_t>(i)].z(), 1.0 - (2.0 * i + 1.0) / n, 1e-12);
      EXPECT_LT(std::abs(d[static_cast<std::size_t>(i)].z()), 1.0);
      mean += d[static_cast<std::size_t>(i)];
      for (int j = 0; j < i; ++j) {
        min_angle = std::min(
            min_angle, std::acos(std::clamp(d[static_cast<std::size_t>(i)].dot(d[static_cast<std::size_t>(j)]), -1.0, 1.0)));
      }
    }
    // Evenly spread: the mean is near the centre and no two directions crowd each other (a random
    // set of n directions has a minimum separation of order 1/n rad, far below this).
    EXPECT_LT((mean / n).norm(), 0.5 / n + 0.02) << n;
    EXPECT_GT(min_angle, 2.5 / std::sqrt(static_cast<double>(n))) << n;
  }
}

// A 4 m × 3 m × 2.5 m grid, all unknown, with chosen voxels set free.
struct PoolFixture : ::testing::Test {
  OccupancyGrid grid{Aabb{Vec3f::Zero(), Vec3f(4.f, 3.f, 2.5f)}, OccupancyGridConfig{}};
  CandidatePoolConfig cfg;
  void SetUp() override { cfg.floor_levels_z_m = {0.0}; }
  void setLayer(double z, VoxelState s) {
    const int vz = grid.voxelAt(Vec3d(0.1, 0.1, z)).z;
    for (int y = 0; y < grid.dims().y(); ++y)
      for (int x = 0; x < grid.dims().x(); ++x) grid.set({x, y, vz}, s);
  }
};

TEST_F(PoolFixture, StageZeroLatticeOnFreeVoxelsOnly) {
  setLayer(1.5, VoxelState::kFree);
  CandidatePool pool(cfg);
  const std::size_t added = pool.update(grid);
  // 80 × 60 voxels, every 20th: x ∈ {0,20,40,60}, y ∈ {0,20,40}: 12 positions × 5 views.
  EXPECT_EQ(added, 12u * 5u);
  EXPECT_EQ(pool.size(), 60u);
  std::uint64_t last = 0;
  bool first = true;
  for (const auto& [key, c] : pool.candidates()) {
    if (!first) {
      EXPECT_GT(key, last);
    }
    first = false;
    last = key;
    EXPECT_EQ(c.voxel.x % 20, 0);
    EXPECT_EQ(c.voxel.y % 20, 0);
    EXPECT_EQ(grid.state(c.voxel), VoxelState::kFree);
    EXPECT_NEAR(c.T_W_C.translation().z(), 1.525, 1e-5);
    EXPECT_EQ(key, grid.linear(c.voxel) * CandidatePool::kMaxViews + static_cast<std::uint64_t>(c.view));
    // The camera looks along the Fibonacci direction of its view.
    const Vec3d fwd = c.T_W_C.linear().col(2).cast<double>();
    EXPECT_NEAR((fwd - fibonacciDirections(5)[static_cast<std::size_t>(c.view)]).norm(), 0, 1e-5);
  }
  // Sampled voxels are never added twice, even after pruning.
  EXPECT_EQ(pool.update(grid), 0u);
  for (auto& [k, c] : pool.candidates()) c.ig = 0;
  EXPECT_EQ(pool.prune(100), 60u);
  EXPECT_EQ(pool.update(grid), 0u);
}

TEST_F(PoolFixture, NearSurfaceIsNoCandidateAndNewFreeVoxelsJoinLater) {
  setLayer(1.5, VoxelState::kFreeNearSurface);
  CandidatePool pool(cfg);
  EXPECT_EQ(pool.update(grid), 0u);
  grid.set({20, 20, grid.voxelAt(Vec3d(0, 0, 1.5)).z}, VoxelState::kFree);
  EXPECT_EQ(pool.update(grid), 5u);
  grid.set({21, 20, grid.voxelAt(Vec3d(0, 0, 1.5)).z}, VoxelState::kFree);  // off the lattice
  EXPECT_EQ(pool.update(grid), 0u);
}

TEST_F(PoolFixture, PruneByShareOfPixelsAndStageTwo) {
  setLayer(1.5, VoxelState::kFree);
  setLayer(1.0, VoxelState::kFree);
  setLayer(1.9, VoxelState::kFree);
  CandidatePool pool(cfg);
  pool.update(grid);
  int i = 0;
  for (auto& [k, c] : pool.candidates()) c.ig = (i++ % 2) ? 100 : 15;  // 0.5 % of 3225 = 16.1
  EXPECT_EQ(pool.prune(3225), 30u);
  EXPECT_FALSE(pool.lastStage());
  for (auto& [k, c] : pool.candidates()) c.ig = 0;
  pool.prune(3225);
  ASSERT_TRUE(pool.advanceStage());
  EXPECT_TRUE(pool.lastStage());
  EXPECT_FALSE(pool.advanceStage());
  // Stage 1: every 10 voxels (x 8 values, y 6 values) at two heights, 15 views each.
  EXPECT_EQ(pool.update(grid), 8u * 6u * 2u * 15u);
  for (const auto& [k, c] : pool.candidates()) {
    EXPECT_EQ(c.stage, 1);
    EXPECT_GE(c.view, 5);  // view indices of stage 1 follow stage 0's, so keys never collide
    EXPECT_LT(c.view, 20);
  }
}

TEST_F(PoolFixture, HeightsAreAboveEachFloorLevel) {
  cfg.floor_levels_z_m = {0.0, 0.5};
  setLayer(1.5, VoxelState::kFree);
  setLayer(2.0, VoxelState::kFree);
  CandidatePool pool(cfg);
  EXPECT_EQ(pool.update(grid), 2u * 12u * 5u);
}

TEST(PoolConfig, BadValuesNameTheField) {
  CandidatePoolConfig c;
  c.stages[1].views = 0;
  try {
    c.validate();
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("stages[1].views"), std::string::npos) << e.what();
  }
}

TEST(InfoGain, DownscaledCameraKeepsTheFieldOfView) {
  const PinholeCamera s = PinholeCamera::activeGamerQuarter();
  const PinholeCamera d = downscaledCamera(s, 4);
  EXPECT_EQ(d.width, 75);
  EXPECT_EQ(d.height, 43);
  EXPECT_NEAR(d.hfovRad(), s.hfovRad(), 1e-6);
  // The image centre stays the principal point's relative position.
  EXPECT_NEAR((d.cx + 0.5) / d.width, (s.cx + 0.5) / s.width, 1e-6);
  EXPECT_NEAR((d.cy + 0.5) / d.height, (s.cy + 0.5) / s.height, 1e-6);
}

GaussianMap randomMap(int n, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<float> u(-1.f, 1.f);
  GaussianMap m;
  for (int i = 0; i < n; ++i) {
    m.add(Vec3f(u(rng) * 2, u(rng) * 2, 2.5f + u(rng)), std::log(0.03f + 0.05f * (u(rng) + 1)), u(rng) * 2,
          Vec3f(0.5f, 0.5f, 0.5f));
  }
  return m;
}

TEST(InfoGain, UncoveredPixelsEqualThePlainCoverageRender) {
  const GaussianMap map = randomMap(400, 3);
  const PinholeCamera sensor = PinholeCamera::activeGamerQuarter();
  std::vector<Pose> poses;
  for (const Vec3f& p : {Vec3f(0, 0, 0), Vec3f(0.3f, 0, 0)}) {
    for (const Vec3d& d : fibonacciDirections(5)) {
      Pose T = Pose::Identity();
      T.translation() = p;
      // Tilt the Fibonacci directions towards +z (where the Gaussians are) so some views see them.
      T.linear() = lookAt(p, (d + Vec3d(0, 0, 1.2)).normalized().cast<float>()).linear();
      poses.push_back(T);
    }
  }
  InfoGainConfig cfg;
  cfg.num_threads = 1;
  const InfoGain ig1(sensor, cfg);
  cfg.num_threads = 2;
  const InfoGain ig2(sensor, cfg);
  const auto a = ig1.uncoveredPixels(map, poses);
  const auto b = ig2.uncoveredPixels(map, poses);
  EXPECT_EQ(a, b);
  const Rasterizer<float> ref(cfg.raster);
  bool some_covered = false;
  for (std::size_t i = 0; i < poses.size(); ++i) {
    const auto cov = ref.coverage(gaussianParams(map), ig1.camera(), poses[i]);
    const int expected = static_cast<int>(std::count(cov.begin(), cov.end(), std::uint8_t{0}));
    EXPECT_EQ(a[i], expected) << i;
    some_covered |= expected < ig1.pixels();
  }
  EXPECT_TRUE(some_covered);
  // Without a map every pixel is uncovered.
  EXPECT_EQ(ig1.uncoveredPixels(GaussianMap{}, poses), std::vector<int>(poses.size(), ig1.pixels()));
}

TEST(InfoGain, GeometricGainByHand) {
  // IG 30 and 10 at distances 1 and 2 (+1e-6) from the current position.
  const std::vector<double> ig = {30, 10};
  const std::vector<Vec3d> pos = {Vec3d(1, 0, 0), Vec3d(0, 2, 0)};
  const auto g = geometricGain(ig, pos, Vec3d::Zero());
  const double e1 = std::exp(1 + 1e-6), e2 = std::exp(2 + 1e-6);
  EXPECT_NEAR(g[0], (1 - e1 / (e1 + e2)) * 30.0 / 40.0, 1e-12);
  EXPECT_NEAR(g[1], (1 - e2 / (e1 + e2)) * 10.0 / 40.0, 1e-12);
  EXPECT_EQ(geometricGain({0, 0}, pos, Vec3d::Zero()), std::vector<double>(2, 0.0));
}

TEST(GeometricSelector, ArgmaxWithTiesToTheLowestIndex) {
  std::vector<Candidate> c(5);
  const double g[] = {0.1, 0.4, 0.2, 0.4, 0.05};
  for (int i = 0; i < 5; ++i) c[static_cast<std::size_t>(i)].geo_gain = g[i];
  OccupancyGrid grid(Aabb{Vec3f::Zero(), Vec3f::Ones()}, OccupancyGridConfig{});
  const PinholeCamera cam;
  GeometricSelector sel;
  const Selection s = sel.select(SelectionContext{grid, cam, nullptr, Pose::Identity(), 0}, c);
  EXPECT_EQ(s.index, 1u);
  EXPECT_EQ(s.reason, SelectionReason::kGeometric);
  c[3].geo_gain = 0.41;
  EXPECT_EQ(sel.select(SelectionContext{grid, cam, nullptr, Pose::Identity(), 0}, c).index, 3u);
  EXPECT_THROW(argmaxGeoGain({}), ConfigError);
}

}  // namespace
}  // namespace occamview
