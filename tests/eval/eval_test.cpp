// Evaluation: metrics against hand-computable cases, GT sampling, reachable and observable space.

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "occamview/core/error.h"
#include "occamview/eval/evaluator.h"
#include "occamview/scene/primitives.h"
#include "occamview/sim/raycaster.h"
#include "occamview/sim/simulator.h"
#include "occamview/splat/gaussian_map.h"

namespace occamview {
namespace {

std::vector<Vec3f> plane(float z, float step = 0.01f, int n = 100) {
  std::vector<Vec3f> p;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) p.emplace_back(i * step, j * step, z);
  return p;
}

TEST(PointMetrics, PointSetAgainstItself) {
  const auto p = plane(0.f);
  const PointMetrics m = pointMetrics(p, p, 0.05);
  EXPECT_EQ(m.gt_points, p.size());
  EXPECT_DOUBLE_EQ(m.accuracy_cm, 0.0);
  EXPECT_DOUBLE_EQ(m.completion_cm, 0.0);
  EXPECT_DOUBLE_EQ(m.completion_ratio_pct, 100.0);
}

TEST(PointMetrics, PlaneShiftedByThreeAndSixCentimetres) {
  const auto gt = plane(0.f);
  const PointMetrics m3 = pointMetrics(plane(0.03f), gt, 0.05);
  EXPECT_NEAR(m3.accuracy_cm, 3.0, 1e-4);
  EXPECT_NEAR(m3.completion_cm, 3.0, 1e-4);
  EXPECT_DOUBLE_EQ(m3.completion_ratio_pct, 100.0);
  const PointMetrics m6 = pointMetrics(plane(0.06f), gt, 0.05);
  EXPECT_NEAR(m6.accuracy_cm, 6.0, 1e-4);
  EXPECT_NEAR(m6.completion_cm, 6.0, 1e-4);
  EXPECT_DOUBLE_EQ(m6.completion_ratio_pct, 0.0);
}

TEST(PointMetrics, HalfMissingIsHalfTheRatio) {
  const auto gt = plane(0.f);
  std::vector<Vec3f> half;
  for (const auto& p : gt)
    if (p.x() < 0.495f) half.push_back(p);
  const PointMetrics m = pointMetrics(half, gt, 0.045);
  EXPECT_DOUBLE_EQ(m.accuracy_cm, 0.0);
  // Columns x = 0.50 … 0.99 lie 1 … 50 cm from the kept half: C.R.@4.5 cm = (50 + 4) / 100 columns.
  EXPECT_NEAR(m.completion_ratio_pct, 54.0, 1e-9);
  double expect = 0;
  for (int c = 50; c < 100; ++c) expect += (c - 49) * 1.0;
  EXPECT_NEAR(m.completion_cm, expect / 100.0, 1e-3);
  // No reconstruction at all: nothing is complete.
  const PointMetrics e = pointMetrics({}, gt, 0.05);
  EXPECT_DOUBLE_EQ(e.completion_ratio_pct, 0.0);
  EXPECT_TRUE(std::isnan(e.completion_cm));
}

TEST(SampleSurface, UniformOverAreaAndSeeded) {
  Mesh m;
  m.addTriangle({0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {255, 0, 0}, 0);  // area 0.5
  m.addTriangle({0, 0, 1}, {3, 0, 1}, {0, 1, 1}, {0, 255, 0}, 1);  // area 1.5
  const int n = 40000;
  const SurfaceSamples s = sampleSurface(m, n, 7);
  ASSERT_EQ(s.points.size(), static_cast<std::size_t>(n));
  int first = 0;
  for (int i = 0; i < n; ++i) {
    const Vec3f p = s.points[static_cast<std::size_t>(i)];
    if (s.instance[static_cast<std::size_t>(i)] == 0) {
      ++first;
      EXPECT_FLOAT_EQ(p.z(), 0.f);
      EXPECT_LE(p.x() + p.y(), 1.f + 1e-5f);
    } else {
      EXPECT_FLOAT_EQ(p.z(), 1.f);
      EXPECT_LE(p.x() / 3.f + p.y(), 1.f + 1e-5f);
    }
    EXPECT_GE(p.x(), -1e-6f);
    EXPECT_GE(p.y(), -1e-6f);
  }
  const double sigma = std::sqrt(n * 0.25 * 0.75);
  EXPECT_NEAR(first, n / 4, 4 * sigma);
  // Uniform inside a triangle: the mean is its centroid.
  Vec3d mean = Vec3d::Zero();
  int k = 0;
  for (int i = 0; i < n; ++i)
    if (s.instance[static_cast<std::size_t>(i)] == 1) {
      mean += s.points[static_cast<std::size_t>(i)].cast<double>();
      ++k;
    }
  mean /= k;
  EXPECT_NEAR(mean.x(), 1.0, 0.02);
  EXPECT_NEAR(mean.y(), 1.0 / 3.0, 0.01);
  const SurfaceSamples again = sampleSurface(m, n, 7);
  EXPECT_EQ(again.points, s.points);
  EXPECT_NE(sampleSurface(m, n, 8).points, s.points);
}

TEST(Observable, BoxRoomWithACubeOnTheFloor) {
  const Scene scene = makeBoxRoom();  // 4 × 3 × 2.5 m, 0.5 m cube at (2.5, 1, 0)
  const Simulator sim(scene);
  const ReachableSpace space =
      reachableSpace(sim.raycaster(), scene.bounds_W, scene.start_T_W_C.translation().cast<double>(), 0.1);
  // Every voxel of the room but the 5 × 5 × 5 inside the cube.
  EXPECT_EQ(space.count, 40u * 30u * 25u - 125u);
  EXPECT_FALSE(space.at(Vec3d(2.75, 1.25, 0.25)));
  EXPECT_TRUE(space.at(Vec3d(2.75, 1.25, 0.75)));

  EvalConfig cfg;
  cfg.gt_density_per_m2 = 0;
  cfg.gt_points = 20000;
  cfg.render_views = 0;
  const SurfaceSamples gt = sampleSurface(scene.mesh, cfg.gt_points, 1);
  const auto obs = observableMask(sim.raycaster(), space, gt, cfg);
  // Not observable: the floor under the cube and the cube's bottom face. Everything else is.
  std::size_t wrong = 0, hidden = 0;
  for (std::size_t i = 0; i < gt.points.size(); ++i) {
    const Vec3f p = gt.points[i];
    const bool under = p.z() < 1e-4f && p.x() > 2.5f && p.x() < 3.f && p.y() > 1.f && p.y() < 1.5f;
    hidden += under;
    if (static_cast<bool>(obs[i]) == under) ++wrong;
  }
  EXPECT_GT(hidden, 50u);
  EXPECT_LE(wrong, gt.points.size() / 1000) << "points on the cube's edges may go either way";
}

TEST(Evaluator, GroundTruthScoresPerfectAndLabelsCoverage) {
  const Scene scene = makeBoxRoom();
  const Simulator sim(scene);
  EvalConfig cfg;
  cfg.gt_density_per_m2 = 0;
  cfg.gt_points = 20000;
  cfg.render_views = 2;
  const Evaluator ev(scene, sim, cfg);
  ASSERT_EQ(ev.heldOutViews().size(), 2u);
  CoverageLabels labels;
  const EvalMetrics m = ev.evaluatePoints(ev.gt().points, &labels);
  EXPECT_DOUBLE_EQ(m.observable.completion_ratio_pct, 100.0);
  EXPECT_DOUBLE_EQ(m.all.completion_cm, 0.0);
  EXPECT_NEAR(m.all.accuracy_cm, 0.0, 1e-9);
  EXPECT_GT(m.objects_all.gt_points, 0u);
  EXPECT_EQ(m.objects_by_class.count("box"), 1u);
  EXPECT_EQ(labels.covered, std::vector<std::uint8_t>(ev.gt().points.size(), 1));
  // Only the floor: the object points and the walls are missing.
  std::vector<Vec3f> floor;
  for (std::size_t i = 0; i < ev.gt().points.size(); ++i)
    if (ev.gt().instance[i] == 0) floor.push_back(ev.gt().points[i]);
  const EvalMetrics f = ev.evaluatePoints(floor);
  EXPECT_NEAR(f.all.accuracy_cm, 0.0, 1e-9);
  EXPECT_LT(f.all.completion_ratio_pct, 60.0);
  EXPECT_GT(f.objects_observable.completion_cm, 5.0);
  // Per instance: the instances' point counts add up to the object group's, and a lone object
  // instance (the cube, the room's one object) equals its class.
  std::size_t instance_points = 0;
  for (const auto& [id, im] : f.objects_by_instance) {
    EXPECT_FALSE(scene.objects.at(static_cast<std::size_t>(id)).structural);
    EXPECT_EQ(im.class_name, scene.objects.at(static_cast<std::size_t>(id)).class_name);
    instance_points += im.points.gt_points;
  }
  EXPECT_EQ(instance_points, f.objects_observable.gt_points);
  ASSERT_EQ(f.objects_by_instance.size(), 1u);
  const PointMetrics& cube = f.objects_by_instance.begin()->second.points;
  EXPECT_EQ(cube.completion_cm, f.objects_by_class.at("box").completion_cm);
  EXPECT_EQ(cube.completion_ratio_pct, f.objects_by_class.at("box").completion_ratio_pct);
  // The mesh area fractions: the floor is 12 of 12 + 12 + 2·(4 + 3)·2.5 + cube.
  const double floor_share = static_cast<double>(floor.size()) / ev.gt().points.size();
  EXPECT_NEAR(floor_share, 12.0 / (24 + 35 + 1.5), 0.01);
}

}  // namespace
}  // namespace occamview

namespace occamview {
namespace {

// Without held-out views or without Gaussians there is no rendering measurement: null in JSON,
// never 0 (a depth L1 of 0 reads as perfect). A mean at 1e30 m is an error, not a 2^64 m distance.
TEST(Evaluator, NoViewsOrNoGaussiansGiveNoRenderingMetricsAndBrokenMapsAnError) {
  const Scene scene = makeBoxRoom();
  const Simulator sim(scene);
  EvalConfig cfg;
  cfg.gt_density_per_m2 = 0;
  cfg.gt_points = 5000;
  cfg.render_views = 1;
  const Evaluator ev(scene, sim, cfg);
  const GaussianMap empty;
  const EvalMetrics m = ev.evaluate(empty);
  EXPECT_TRUE(std::isnan(m.psnr_db) && std::isnan(m.ssim) && std::isnan(m.depth_l1_cm));
  EXPECT_NE(evaluationJson("box", "empty", m).find("\"depth_l1_cm\": null"), std::string::npos);
  cfg.render_views = 0;
  const Evaluator no_views(scene, sim, cfg);
  GaussianMap one;
  one.add(Vec3f(1, 1, 1), -3.f, 2.f, Vec3f(0.5f, 0.5f, 0.5f));
  EXPECT_TRUE(std::isnan(no_views.evaluate(one).psnr_db));
  EXPECT_FALSE(std::isnan(ev.evaluate(one).psnr_db));
  one.add(Vec3f(1e30f, 0, 0), -3.f, 2.f, Vec3f(0.5f, 0.5f, 0.5f));
  EXPECT_THROW(ev.evaluate(one), FormatError);
}

}  // namespace
}  // namespace occamview

namespace occamview {
namespace {

// Accuracy to the GT surface: exact surface points of the analytic box room score 0 whatever
// the GT sampling, points 2 cm off the floor score 2 cm; the earlier definition (to the nearest
// GT sample) measures the spacing of the samples instead.
TEST(Evaluator, AccuracyToTheSurfaceIsZeroForExactSurfacePoints) {
  const Scene scene = makeBoxRoom();
  const Simulator sim(scene);
  EvalConfig cfg;
  cfg.gt_density_per_m2 = 0;
  cfg.gt_points = 5000;
  cfg.render_views = 0;
  const Evaluator ev(scene, sim, cfg);
  std::vector<Vec3f> on, off;
  for (int i = 0; i < 60; ++i)
    for (int j = 0; j < 40; ++j) {
      const float x = 0.05f + 0.061f * i, y = 0.05f + 0.0707f * j;  // the room is [0, 4] × [0, 3] × [0, 2.5]
      if (x > 2.4f && x < 3.1f && y > 0.9f && y < 1.6f) continue;   // the cube stands at [2.5, 3] × [1, 1.5]
      on.emplace_back(x, y, 0.f);                                   // floor
      on.emplace_back(x, y, 2.5f);                                  // ceiling
      off.emplace_back(x, y, 0.02f);                                // 2 cm above the floor
    }
  for (int i = 0; i < 40; ++i)
    for (int k = 0; k < 25; ++k) on.emplace_back(0.f, 0.05f + 0.0725f * i, 0.05f + 0.096f * k);  // the x = 0 wall
  const EvalMetrics m = ev.evaluatePoints(on);
  EXPECT_NEAR(m.all.accuracy_cm, 0.0, 1e-9);  // 0 up to the rounding of the point–triangle arithmetic
  EXPECT_NEAR(m.observable.accuracy_cm, 0.0, 1e-9);
  EXPECT_GT(m.all.accuracy_samples_cm, 0.5) << "5000 samples over 61.5 m² lie about 11 cm apart";
  EXPECT_NEAR(ev.evaluatePoints(off).all.accuracy_cm, 2.0, 1e-4);
  cfg.accuracy = "samples";
  const Evaluator old(scene, sim, cfg);
  EXPECT_EQ(old.evaluatePoints(on).all.accuracy_cm, m.all.accuracy_samples_cm);
  cfg.accuracy = "mesh";
  EXPECT_THROW(cfg.validate(), ConfigError);
}

// GT samples at a density per m² of mesh area (eval.gt_density_per_m2).
TEST(Evaluator, GroundTruthSamplesAtAFixedDensity) {
  const Scene scene = makeBoxRoom();
  EvalConfig cfg;
  cfg.gt_density_per_m2 = 1000;
  EXPECT_EQ(gtSampleCount(scene.mesh, cfg), static_cast<int>(std::ceil(1000 * scene.mesh.area())));
  cfg.gt_density_per_m2 = 0;
  cfg.gt_points = 1234;
  EXPECT_EQ(gtSampleCount(scene.mesh, cfg), 1234);
}

// The closest point of a triangle against a slow reference (a dense barycentric grid), and the
// BVH query against all triangles, on random input.
TEST(SurfaceDistance, ClosestPointOnTriangleAndTheBvhQueryMatchReferences) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> U(-1, 1);
  for (int trial = 0; trial < 200; ++trial) {
    const Vec3d a(U(rng), U(rng), U(rng)), b(U(rng), U(rng), U(rng)), c(U(rng), U(rng), U(rng)),
        p(2 * U(rng), 2 * U(rng), 2 * U(rng));
    const double fast = (closestPointOnTriangle(p, a, b, c) - p).norm();
    double slow = 1e300;
    const int n = 300;
    for (int i = 0; i <= n; ++i)
      for (int j = 0; i + j <= n; ++j)
        slow = std::min(slow, (a + (b - a) * (i / double(n)) + (c - a) * (j / double(n)) - p).norm());
    EXPECT_LE(fast, slow + 1e-12) << trial;
    EXPECT_NEAR(fast, slow, 0.01) << trial;  // the grid's resolution
  }
  const Scene scene = makeBoxRoom();
  const Raycaster rays(scene.mesh);
  std::uniform_real_distribution<float> V(-1.f, 5.f);
  for (int trial = 0; trial < 300; ++trial) {
    const Vec3f p(V(rng), V(rng), V(rng));
    double brute = 1e300;
    for (const auto& t : scene.mesh.triangles) {
      const Vec3d q =
          closestPointOnTriangle(p.cast<double>(), scene.mesh.positions_W[t[0]].cast<double>(),
                                 scene.mesh.positions_W[t[1]].cast<double>(), scene.mesh.positions_W[t[2]].cast<double>());
      brute = std::min(brute, (q - p.cast<double>()).norm());
    }
    EXPECT_NEAR(rays.surfaceDistance(p), brute, 1e-6) << trial;
  }
  EXPECT_TRUE(std::isinf(rays.surfaceDistance(Vec3f(100, 100, 100), 1.f)));
}

}  // namespace
}  // namespace occamview
