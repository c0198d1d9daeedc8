#include "occamview/sim/raycaster.h"

#include <gtest/gtest.h>

#include <random>

using namespace occamview;

namespace {
// Möller–Trumbore in double: the slow, obvious reference.
double rayTriangle(const Vec3d& o, const Vec3d& d, const Vec3d& a, const Vec3d& b, const Vec3d& c) {
  const Vec3d e1 = b - a, e2 = c - a, p = d.cross(e2);
  const double det = e1.dot(p);
  if (std::abs(det) < 1e-14) return -1;
  const Vec3d s = o - a;
  const double u = s.dot(p) / det;
  if (u < 0 || u > 1) return -1;
  const Vec3d q = s.cross(e1);
  const double v = d.dot(q) / det;
  if (v < 0 || u + v > 1) return -1;
  return e2.dot(q) / det;
}
}  // namespace

TEST(Raycaster, AgreesWithBruteForceOnRandomSoup) {
  std::mt19937 rng(42);
  std::uniform_real_distribution<float> U(-1.f, 1.f);
  Mesh m;
  for (int i = 0; i < 300; ++i) {
    const Vec3f c(U(rng) * 3, U(rng) * 3, U(rng) * 3);
    m.addTriangle(c + 0.4f * Vec3f(U(rng), U(rng), U(rng)), c + 0.4f * Vec3f(U(rng), U(rng), U(rng)),
                  c + 0.4f * Vec3f(U(rng), U(rng), U(rng)), {1, 2, 3}, 0);
  }
  Raycaster rc(m);
  int hits = 0;
  for (int r = 0; r < 3000; ++r) {
    const Vec3f o(U(rng) * 5, U(rng) * 5, U(rng) * 5);
    const Vec3f d = Vec3f(U(rng), U(rng), U(rng)).normalized();
    double best = 1e300;
    int best_f = -1;
    for (std::size_t f = 0; f < m.numTriangles(); ++f) {
      const auto& t = m.triangles[f];
      const double tt = rayTriangle(o.cast<double>(), d.cast<double>(), m.positions_W[t[0]].cast<double>(),
                                    m.positions_W[t[1]].cast<double>(), m.positions_W[t[2]].cast<double>());
      if (tt > 0 && tt < best) {
        best = tt;
        best_f = static_cast<int>(f);
      }
    }
    const RayHit h = rc.intersect(o, d);
    ASSERT_EQ(h.hit(), best_f >= 0) << "ray " << r;
    if (best_f >= 0) {
      ++hits;
      EXPECT_NEAR(h.t, best, 1e-4);
      EXPECT_TRUE(rc.occluded(o, d, 0.f, static_cast<float>(best) + 1e-3f));
      EXPECT_FALSE(rc.occluded(o, d, 0.f, static_cast<float>(best) - 1e-3f));
    }
  }
  EXPECT_GT(hits, 150);  // enough hits for the comparison to mean something
}

TEST(Raycaster, Packet8EqualsSingleRays) {
  Mesh m;
  m.addQuad({-1, -1, 2}, {1, -1, 2}, {1, 1, 2}, {-1, 1, 2}, {1, 1, 1}, 0);
  Raycaster rc(m);
  Vec3f o[8], d[8];
  bool valid[8];
  for (int i = 0; i < 8; ++i) {
    o[i] = Vec3f::Zero();
    d[i] = Vec3f(0.2f * (i - 4), 0.1f * i, 1.f);
    valid[i] = i != 3;
  }
  RayHit h[8];
  rc.intersect8(o, d, valid, h);
  for (int i = 0; i < 8; ++i) {
    const RayHit s = rc.intersect(o[i], d[i]);
    if (!valid[i]) {
      EXPECT_FALSE(h[i].hit());
      continue;
    }
    EXPECT_EQ(h[i].triangle, s.triangle);
    EXPECT_FLOAT_EQ(h[i].t, s.t);
  }
}

TEST(Raycaster, EmptyMeshHitsNothing) {
  Raycaster rc(Mesh{});
  EXPECT_FALSE(rc.intersect(Vec3f::Zero(), Vec3f::UnitX()).hit());
}
