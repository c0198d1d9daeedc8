#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "occamview/scene/polygon2d.h"

using namespace occamview;
using namespace occamview::poly2d;

namespace {
// A random star-shaped (simple, generally non-convex) polygon.
Polygon randomStar(std::mt19937& rng, int n) {
  std::uniform_real_distribution<double> R(0.3, 1.0);
  Polygon p;
  for (int i = 0; i < n; ++i) {
    const double a = 2 * std::numbers::pi * i / n;
    const double r = R(rng);
    p.emplace_back(r * std::cos(a), r * std::sin(a));
  }
  return p;
}
}  // namespace

TEST(Polygon2d, TriangulationCoversTheAreaInBothWindings) {
  std::mt19937 rng(11);
  for (int trial = 0; trial < 300; ++trial) {
    Polygon p = randomStar(rng, 3 + trial % 20);
    if (trial % 2) p = Polygon(p.rbegin(), p.rend());
    const auto tris = triangulate(p);
    double area = 0;
    for (const auto& t : tris) {
      const double a = signedArea({p[t[0]], p[t[1]], p[t[2]]});
      EXPECT_GT(a, 0) << "triangles must be counter-clockwise";
      area += a;
    }
    EXPECT_NEAR(area, std::abs(signedArea(p)), 1e-9) << "trial " << trial;
    EXPECT_EQ(tris.size(), p.size() - 2);
  }
}

TEST(Polygon2d, CollinearAndDuplicatePointsAreHandled) {
  const Polygon p{{0, 0}, {1, 0}, {2, 0}, {2, 0}, {2, 1}, {0, 1}};
  double area = 0;
  for (const auto& t : triangulate(p)) area += signedArea({p[t[0]], p[t[1]], p[t[2]]});
  EXPECT_NEAR(area, 2.0, 1e-12);
}

TEST(Polygon2d, ClipConvexMatchesAnalyticOverlap) {
  const Polygon a{{0, 0}, {2, 0}, {2, 2}, {0, 2}};
  const Polygon b{{1, 1}, {3, 1}, {3, 3}, {1, 3}};
  EXPECT_NEAR(std::abs(signedArea(clipConvex(a, b))), 1.0, 1e-12);
  const Polygon c{{5, 5}, {6, 5}, {6, 6}};
  EXPECT_TRUE(clipConvex(a, c).size() < 3);
  EXPECT_NEAR(segmentDistance({0, 1}, {-1, 0}, {1, 0}), 1.0, 1e-12);
  EXPECT_TRUE(contains(a, {1, 1}));
  EXPECT_FALSE(contains(a, {3, 1}));
  const auto x = lineIntersection({0, 0}, {1, 1}, {0, 1}, {1, 0});
  ASSERT_TRUE(x);
  EXPECT_TRUE(x->isApprox(Vec2d(0.5, 0.5)));
  EXPECT_FALSE(lineIntersection({0, 0}, {1, 0}, {0, 1}, {1, 1}));
}
