#include "nearest_grid.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "occamview/core/error.h"

namespace occamview {
namespace {

// Brute force with nanoflann's arithmetic: the exact float distance of the nearest point.
float bruteNearest(const std::vector<Vec3f>& pts, const Vec3f& q) {
  float best = std::numeric_limits<float>::infinity();
  for (const Vec3f& p : pts) {
    const float dx = q.x() - p.x(), dy = q.y() - p.y(), dz = q.z() - p.z();
    float r = 0;
    r += dx * dx;
    r += dy * dy;
    r += dz * dz;
    best = std::min(best, r);
  }
  return std::sqrt(best);
}

// Points on a few surfaces of a room (planes and a sphere), like evaluation samples, and
// queries near them, far from them and outside the points' box.
std::vector<Vec3f> surfacePoints(std::mt19937& rng, int n) {
  std::uniform_real_distribution<float> U(0, 1);
  std::vector<Vec3f> p;
  for (int i = 0; i < n; ++i) {
    switch (i % 4) {
      case 0:
        p.emplace_back(4 * U(rng), 3 * U(rng), 0.f);
        break;
      case 1:
        p.emplace_back(0.f, 3 * U(rng), 2.5f * U(rng));
        break;
      case 2:
        p.emplace_back(4 * U(rng), 3.f, 2.5f * U(rng));
        break;
      default: {
        const Vec3f d = Vec3f(U(rng) - 0.5f, U(rng) - 0.5f, U(rng) - 0.5f).normalized();
        p.push_back(Vec3f(2, 1.5f, 0.8f) + 0.4f * d);
      }
    }
  }
  return p;
}

TEST(NearestGrid, DistancesEqualBruteForceBitForBit) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> U(-1.5f, 5.5f), J(-0.03f, 0.03f);
  for (int n : {1, 2, 17, 3000}) {
    const std::vector<Vec3f> pts = surfacePoints(rng, n);
    std::vector<Vec3f> q;
    for (int i = 0; i < 1500; ++i) q.push_back(pts[static_cast<std::size_t>(i) % pts.size()] + Vec3f(J(rng), J(rng), J(rng)));
    for (int i = 0; i < 1500; ++i) q.emplace_back(U(rng), U(rng), U(rng));  // anywhere, also outside the box
    q.push_back(pts.front());                                               // a point itself: distance 0
    for (float cell : {0.f, 0.013f, 0.2f}) {
      const NearestGrid grid(pts, cell);
      for (int threads : {1, 2, 3}) {
        std::vector<std::uint32_t> at;
        std::size_t fallbacks = 0;
        const std::vector<float> d = grid.distances(q, threads, &at, &fallbacks);
        ASSERT_EQ(d.size(), q.size());
        for (std::size_t i = 0; i < q.size(); ++i) {
          ASSERT_EQ(d[i], bruteNearest(pts, q[i])) << "n " << n << " cell " << cell << " query " << i;
          ASSERT_LT(at[i], pts.size());
          ASSERT_EQ(d[i], bruteNearest({pts[at[i]]}, q[i])) << "the index names a point at that distance";
        }
        EXPECT_LT(fallbacks, q.size());  // the rings settle most (the near ones)
      }
    }
  }
}

TEST(NearestGrid, TiedAndDuplicatePointsAndEmptySets) {
  // A lattice of duplicated points: every query equidistant from several.
  std::vector<Vec3f> pts;
  for (int x = 0; x < 6; ++x)
    for (int y = 0; y < 6; ++y)
      for (int k = 0; k < 2; ++k) pts.emplace_back(0.1f * static_cast<float>(x), 0.1f * static_cast<float>(y), 0.f);
  std::vector<Vec3f> q;
  for (int x = 0; x < 12; ++x)
    for (int y = 0; y < 12; ++y) q.emplace_back(0.05f * static_cast<float>(x), 0.05f * static_cast<float>(y), 0.05f);
  const NearestGrid grid(pts, 0.1f);
  const std::vector<float> d = grid.distances(q, 2);
  for (std::size_t i = 0; i < q.size(); ++i) EXPECT_EQ(d[i], bruteNearest(pts, q[i]));
  const NearestGrid empty(std::vector<Vec3f>{});
  const std::vector<float> none = empty.distances(q, 1);
  ASSERT_EQ(none.size(), q.size());
  for (float v : none) EXPECT_TRUE(std::isnan(v));
  EXPECT_TRUE(grid.distances({}, 1).empty());
}

TEST(NearestGrid, NonFinitePointsAreRefusedAndNonFiniteQueriesGetNaN) {
  const float nan = std::numeric_limits<float>::quiet_NaN(), inf = std::numeric_limits<float>::infinity();
  EXPECT_THROW(NearestGrid({Vec3f(0, 0, 0), Vec3f(nan, 0, 0)}), ConfigError);
  EXPECT_THROW(NearestGrid({Vec3f(0, inf, 0)}), ConfigError);
  const NearestGrid grid({Vec3f(0, 0, 0), Vec3f(1, 0, 0)});
  const std::vector<float> d = grid.distances({Vec3f(nan, 0, 0), Vec3f(0.9f, 0, 0), Vec3f(0, 0, -inf)}, 2);
  EXPECT_TRUE(std::isnan(d[0]));
  EXPECT_EQ(d[1], bruteNearest({Vec3f(0, 0, 0), Vec3f(1, 0, 0)}, Vec3f(0.9f, 0, 0)));
  EXPECT_TRUE(std::isnan(d[2]));
}

TEST(NearestGrid, HugeExtentStaysWithinTheCellCap) {
  const std::vector<Vec3f> pts = {Vec3f(0, 0, 0), Vec3f(1000, 1000, 100), Vec3f(500, 1, 1)};
  const NearestGrid grid(pts);
  EXPECT_GT(grid.cell(), NearestGrid::kDefaultCell);
  const std::vector<Vec3f> q = {Vec3f(499, 2, 1), Vec3f(-5, -5, -5), Vec3f(2000, 0, 0)};
  const std::vector<float> d = grid.distances(q, 1);
  for (std::size_t i = 0; i < q.size(); ++i) EXPECT_EQ(d[i], bruteNearest(pts, q[i]));
}

}  // namespace
}  // namespace occamview
