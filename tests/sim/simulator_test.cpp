#include "occamview/sim/simulator.h"

#include <gtest/gtest.h>

#include <random>

#include "occamview/core/error.h"
#include "occamview/scene/primitives.h"

using namespace occamview;

namespace {
// Exact z-depth of a camera ray inside the axis-aligned box [0, S] (the room's inner faces).
double boxDepth(const Vec3d& o, const Vec3d& d_W, const Vec3d& S, double dz_C) {
  double t = 1e300;
  for (int a = 0; a < 3; ++a) {
    if (std::abs(d_W[a]) < 1e-15) continue;
    for (double plane : {0.0, S[a]}) {
      const double tt = (plane - o[a]) / d_W[a];
      if (tt > 0 && tt < t) t = tt;
    }
  }
  return t * dz_C;  // d_W has unit camera-z component: t is already z-depth when dz_C = 1
}
}  // namespace

TEST(Simulator, BoxRoomDepthIsExact) {
  BoxRoomConfig cfg;
  cfg.with_object = false;
  const Scene s = makeBoxRoom(cfg);
  Simulator sim(s);
  std::mt19937 rng(9);
  std::uniform_real_distribution<float> U(0.3f, 0.7f);
  for (int trial = 0; trial < 8; ++trial) {
    const Vec3f eye(U(rng) * 4.f, U(rng) * 3.f, U(rng) * 2.5f);
    const Eigen::Quaternionf q = Eigen::Quaternionf::UnitRandom();
    const Pose T = poseFromTranslationQuaternion(eye, q);
    const Frame f = sim.render(T);
    double max_err = 0;
    for (int v = 0; v < f.camera.height; ++v) {
      for (int u = 0; u < f.camera.width; ++u) {
        const Vec3d d_W = (T.linear() * f.camera.rayDirection(static_cast<float>(u), static_cast<float>(v))).cast<double>();
        const double ref = boxDepth(eye.cast<double>(), d_W, Vec3d(4, 3, 2.5), 1.0);
        max_err = std::max(max_err, std::abs(ref - f.depth.at(u, v)));
        ASSERT_GE(f.instance.at(u, v), 0);
      }
    }
    EXPECT_LT(max_err, 1e-4) << "trial " << trial;
  }
}

TEST(Simulator, InstanceIdsMatchTheFacesHit) {
  const Scene s = makeBoxRoom();
  Simulator sim(s);
  const Pose T = lookAt(Vec3f(0.5f, 0.5f, 1.5f), Vec3f(2.75f, 1.25f, 0.25f) - Vec3f(0.5f, 0.5f, 1.5f));
  const Frame f = sim.render(T);
  int cube = 0, mismatches = 0;
  for (int v = 0; v < f.camera.height; ++v) {
    for (int u = 0; u < f.camera.width; ++u) {
      const Vec3f p_W = T * f.camera.unproject(Vec2f(static_cast<float>(u), static_cast<float>(v)), f.depth.at(u, v));
      // Which box face does the hit point lie on? Room faces by coordinate, else the cube.
      int expect;
      const float e = 1e-3f;
      const Vec3f cmin(2.5f, 1.f, 0.f), cmax(3.f, 1.5f, 0.5f);
      const bool on_cube = (p_W.array() >= (cmin.array() - e)).all() && (p_W.array() <= (cmax.array() + e)).all() && p_W.z() > e;
      if (on_cube)
        expect = 6;
      else if (p_W.z() < e)
        expect = 0;
      else if (p_W.z() > 2.5f - e)
        expect = 1;
      else if (p_W.y() < e)
        expect = 2;
      else if (p_W.y() > 3.f - e)
        expect = 3;
      else if (p_W.x() < e)
        expect = 4;
      else
        expect = 5;
      cube += expect == 6;
      mismatches += f.instance.at(u, v) != expect;
    }
  }
  EXPECT_GT(cube, 500);
  EXPECT_LT(mismatches, 60);  // only pixels within 1 mm of an edge may go either way (0.1 %)
}

TEST(Simulator, SameImagesAtAnyThreadCount) {
  const Scene s = makeBoxRoom();
  SimulatorConfig c1, c2;
  c1.num_threads = 1;
  c2.num_threads = 2;
  Simulator a(s, c1), b(s, c2);
  const Pose T = lookAt(Vec3f(1, 1, 1.2f), Vec3f(1, 0.3f, -0.2f));
  const Frame fa = a.render(T), fb = b.render(T);
  EXPECT_EQ(fa.rgb.values(), fb.rgb.values());
  EXPECT_EQ(fa.depth.values(), fb.depth.values());
  EXPECT_EQ(fa.instance.values(), fb.instance.values());
}

TEST(Simulator, FullResolutionCameraWorks) {
  const Scene s = makeBoxRoom();
  SimulatorConfig c;
  c.camera = PinholeCamera::activeGamerFull();
  Simulator sim(s, c);
  const Frame f = sim.render(s.start_T_W_C);
  EXPECT_EQ(f.depth.width(), 1200);
  EXPECT_EQ(f.depth.height(), 680);
  // Looking along +x from (2, 1.5, 1.5): the centre pixel sees the x = 4 wall at depth 2.
  EXPECT_NEAR(f.depth.at(600, 340), 2.0f, 2e-3f);
}

TEST(Simulator, MaxDepthInvalidatesFarPixels) {
  const Scene s = makeBoxRoom();
  SimulatorConfig c;
  c.max_depth_m = 1.0f;
  Simulator sim(s, c);
  const Frame f = sim.render(s.start_T_W_C);
  for (float d : f.depth.values()) EXPECT_TRUE(d == 0.f || d <= 1.0f);
}

// sim.supersample: with flat colours (ambient 1, no diffuse term) the anti-aliased colour equals
// the point-sampled one inside a face and is a convex mix of the colours around it at an edge;
// depth and instance stay those of the pixel centre.
TEST(Simulator, SupersampledColourIsTheFaceColourInsideAndAConvexMixAtEdges) {
  const Scene s = makeBoxRoom();
  SimulatorConfig point, aa;
  point.ambient = aa.ambient = 1.f;
  point.diffuse = aa.diffuse = 0.f;
  point.supersample = 1;
  aa.supersample = 3;
  const Simulator sp(s, point), sa(s, aa);
  const Pose T = lookAt(Vec3f(1.f, 1.f, 1.2f), (Vec3f(2.75f, 1.25f, 0.25f) - Vec3f(1.f, 1.f, 1.2f)).normalized());
  const Frame fp = sp.render(T), fa = sa.render(T);
  EXPECT_EQ(fp.depth.values(), fa.depth.values());
  EXPECT_EQ(fp.instance.values(), fa.instance.values());
  int inside = 0, edges = 0, mixed = 0;
  for (int v = 1; v + 1 < fp.camera.height; ++v) {
    for (int u = 1; u + 1 < fp.camera.width; ++u) {
      bool uniform = true;
      int lo[3] = {255, 255, 255}, hi[3] = {0, 0, 0};
      for (int dv = -1; dv <= 1; ++dv)
        for (int du = -1; du <= 1; ++du) {
          uniform = uniform && fp.instance.at(u + du, v + dv) == fp.instance.at(u, v);
          for (int c = 0; c < 3; ++c) {
            lo[c] = std::min<int>(lo[c], fp.rgb.at(u + du, v + dv, c));
            hi[c] = std::max<int>(hi[c], fp.rgb.at(u + du, v + dv, c));
          }
        }
      bool differs = false;
      for (int c = 0; c < 3; ++c) {
        const int a = fa.rgb.at(u, v, c);
        if (uniform) {
          ASSERT_EQ(a, fp.rgb.at(u, v, c)) << u << "," << v;
        } else {
          ASSERT_GE(a, lo[c] - 1) << u << "," << v;  // ±1: rounding of the mean
          ASSERT_LE(a, hi[c] + 1) << u << "," << v;
        }
        differs = differs || a != fp.rgb.at(u, v, c);
      }
      inside += uniform;
      edges += !uniform;
      mixed += !uniform && differs;
    }
  }
  EXPECT_GT(inside, 30000);
  EXPECT_GT(edges, 300);
  EXPECT_GT(mixed, edges / 4) << "edge pixels are mixes, not one side's colour";
}

TEST(Simulator, SupersampleOutsideOneToEightIsRefused) {
  const Scene s = makeBoxRoom();
  SimulatorConfig c;
  c.supersample = 0;
  EXPECT_THROW(Simulator(s, c), ConfigError);
  c.supersample = 9;
  EXPECT_THROW(Simulator(s, c), ConfigError);
}
