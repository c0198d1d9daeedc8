#include "occamview/scene/polygon2d.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>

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

namespace {
// A random convex polygon: points on a jittered circle, in angle order.
Polygon randomConvex(std::mt19937& rng, int n, double cx, double cy, double r) {
  std::uniform_real_distribution<double> U(0.0, 1.0);
  std::vector<double> a;
  for (int i = 0; i < n; ++i) a.push_back(2 * std::numbers::pi * U(rng));
  std::sort(a.begin(), a.end());
  Polygon p;
  for (double t : a) p.emplace_back(cx + r * std::cos(t), cy + r * std::sin(t));
  return p;
}
double edgeDistance(const Polygon& p, const Vec2d& q) {
  double d = 1e300;
  for (std::size_t i = 0; i < p.size(); ++i) d = std::min(d, segmentDistance(q, p[i], p[(i + 1) % p.size()]));
  return d;
}
}  // namespace

// subject \ hole against its definition: areas add up to area(S) − area(S ∩ H), and a point lies
// in exactly one piece when it is in S and not in H (none otherwise), over random convex pairs.
TEST(Polygon2d, SubtractConvexIsTheSetDifferenceInDisjointPieces) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> U(-1.5, 1.5);
  for (int trial = 0; trial < 200; ++trial) {
    const Polygon s = randomConvex(rng, 3 + trial % 6, 0, 0, 1.0);
    const Polygon h = randomConvex(rng, 3 + (trial / 6) % 5, U(rng) * 0.6, U(rng) * 0.6, 0.2 + 0.6 * std::abs(U(rng)) / 1.5);
    const auto pieces = subtractConvex(trial % 2 ? s : Polygon(s.rbegin(), s.rend()), h);
    double area = 0;
    for (const auto& p : pieces) area += std::abs(signedArea(p));
    const double inter = std::abs(signedArea(clipConvex(s, h)));
    ASSERT_NEAR(area, std::abs(signedArea(s)) - inter, 1e-9) << trial;
    for (int k = 0; k < 200; ++k) {
      const Vec2d q(U(rng), U(rng));
      if (edgeDistance(s, q) < 1e-7 || edgeDistance(h, q) < 1e-7) continue;
      int in = 0;
      for (const auto& p : pieces) in += contains(p, q) && edgeDistance(p, q) > 1e-9;
      ASSERT_EQ(in, contains(s, q) && !contains(h, q) ? 1 : 0) << trial << " " << q.transpose();
    }
  }
  // A hole that misses the subject leaves it whole; one that covers it leaves nothing.
  const Polygon sq{{0, 0}, {1, 0}, {1, 1}, {0, 1}};
  EXPECT_EQ(subtractConvex(sq, Polygon{{5, 5}, {6, 5}, {6, 6}}).size(), 1u);
  EXPECT_TRUE(subtractConvex(sq, Polygon{{-1, -1}, {2, -1}, {2, 2}, {-1, 2}}).empty());
}

TEST(Polygon2d, SubtractANonConvexHoleFromTriangles) {
  std::mt19937 rng(5);
  for (int trial = 0; trial < 40; ++trial) {
    const Polygon room{{-2, -2}, {2, -2}, {2, 2}, {-2, 2}};
    std::vector<Polygon> tris;
    std::vector<std::size_t> src;
    for (const auto& t : triangulate(room)) {
      tris.push_back({room[t[0]], room[t[1]], room[t[2]]});
      src.push_back(src.size());
    }
    Polygon hole = randomStar(rng, 5 + trial % 7);
    const auto pieces = subtract(tris, hole, &src);
    ASSERT_EQ(src.size(), pieces.size());
    double area = 0;
    for (const auto& p : pieces) area += std::abs(signedArea(p));
    EXPECT_NEAR(area, 16.0 - std::abs(signedArea(hole)), 1e-9) << trial;
    for (std::size_t i = 0; i < pieces.size(); ++i) {
      // Every piece lies in the triangle it came from.
      for (const auto& v : pieces[i]) EXPECT_TRUE(contains(tris[src[i]], v) || edgeDistance(tris[src[i]], v) < 1e-9);
    }
  }
}

TEST(Polygon2d, SvgPolylinesOfCutOutShapes) {
  const auto r = parseSvgPolyline("M0,0 v1 h1 v-1 z");
  ASSERT_TRUE(r);
  EXPECT_EQ(*r, (Polygon{{0, 0}, {0, 1}, {1, 1}, {1, 0}}));
  const auto l = parseSvgPolyline("M 0.1 0.2 L 0.9,0.2 l 0 0.5 L0.1,0.7Z");
  ASSERT_TRUE(l);
  EXPECT_EQ(l->size(), 4u);
  EXPECT_TRUE((*l)[2].isApprox(Vec2d(0.9, 0.7)));
  EXPECT_FALSE(parseSvgPolyline("M0.71077,0.94769 L0.5,0.5 h0.5 A0.5,0.5 0 1,0 0.71077,0.94769 z"));  // an arc
  EXPECT_FALSE(parseSvgPolyline(""));
  EXPECT_FALSE(parseSvgPolyline("0,0 1,1"));
  EXPECT_FALSE(parseSvgPolyline("M0,0 L1"));
  EXPECT_FALSE(parseSvgPolyline("M0,0 h1 z M2,2 h1 v1 z"));
}
