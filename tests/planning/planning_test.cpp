#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "occamview/occupancy/integrator.h"
#include "occamview/planning/astar_planner.h"
#include "occamview/planning/rrt_planner.h"
#include "occamview/planning/trajectory_smoother.h"
#include "occamview/scene/primitives.h"
#include "occamview/sim/simulator.h"
#include "planning_test_utils.h"

using namespace occamview;
using occamview::test::expectClear;

namespace {

// Two 3 x 3 x 2.5 m rooms side by side (x in [0,3] and [3.1,6.1]) split by a 0.1 m wall; with a
// door the wall has a 0.9 x 2.0 m hole centred at y = 1.5.
Scene twoRooms(bool door) {
  Scene s;
  const Rgb8 c{200, 200, 200};
  auto box = [&](const Vec3f& lo, const Vec3f& hi, const char* cls) {
    Mesh m;
    auto P = [&](int x, int y, int z) { return Vec3f(x ? hi.x() : lo.x(), y ? hi.y() : lo.y(), z ? hi.z() : lo.z()); };
    m.addQuad(P(0, 0, 0), P(0, 1, 0), P(1, 1, 0), P(1, 0, 0), c, 0);
    m.addQuad(P(0, 0, 1), P(1, 0, 1), P(1, 1, 1), P(0, 1, 1), c, 0);
    m.addQuad(P(0, 0, 0), P(1, 0, 0), P(1, 0, 1), P(0, 0, 1), c, 0);
    m.addQuad(P(0, 1, 0), P(0, 1, 1), P(1, 1, 1), P(1, 1, 0), c, 0);
    m.addQuad(P(0, 0, 0), P(0, 0, 1), P(0, 1, 1), P(0, 1, 0), c, 0);
    m.addQuad(P(1, 0, 0), P(1, 1, 0), P(1, 1, 1), P(1, 0, 1), c, 0);
    s.addLabelledMesh(m, cls, true);
  };
  // Outer shell (a box whose faces face inward or outward does not matter to the ray caster).
  box(Vec3f(-0.1f, -0.1f, -0.1f), Vec3f(6.2f, 3.1f, 2.6f), "wall");
  if (door) {
    box(Vec3f(3.0f, 0.0f, 0.0f), Vec3f(3.1f, 1.05f, 2.5f), "wall");
    box(Vec3f(3.0f, 1.95f, 0.0f), Vec3f(3.1f, 3.0f, 2.5f), "wall");
    box(Vec3f(3.0f, 1.05f, 2.0f), Vec3f(3.1f, 1.95f, 2.5f), "wall");
  } else {
    box(Vec3f(3.0f, 0.0f, 0.0f), Vec3f(3.1f, 3.0f, 2.5f), "wall");
  }
  s.bounds_W.min = Vec3f(0, 0, 0);
  s.bounds_W.max = Vec3f(6.1f, 3.0f, 2.5f);
  return s;
}

// Observe both rooms: from each room's centre and from near the doorway, a sweep of views.
OccupancyGrid observe(const Scene& s) {
  Simulator sim(s);
  OccupancyGridConfig cfg;
  cfg.margin_m = 0.1;
  OccupancyGrid g(s.bounds_W, cfg);
  for (const Vec3f& eye : {Vec3f(1.5f, 1.5f, 1.2f), Vec3f(4.6f, 1.5f, 1.2f), Vec3f(2.2f, 1.5f, 1.2f), Vec3f(3.9f, 1.5f, 1.2f)}) {
    for (int yaw = 0; yaw < 12; ++yaw) {
      for (float pitch : {-0.5f, 0.f, 0.5f}) {
        const float a = yaw * static_cast<float>(std::numbers::pi) / 6;
        const Pose T = lookAt(eye, Vec3f(std::cos(a), std::sin(a), pitch));
        const Frame f = sim.render(T);
        integrateDepth(g, f.depth, f.camera, T);
      }
    }
  }
  return g;
}

}  // namespace

TEST(Planning, RrtAndAstarFindAPathThroughTheDoor) {
  const Scene s = twoRooms(true);
  const OccupancyGrid g = observe(s);
  const Vec3d start(1.5, 1.5, 1.2), goal(4.6, 1.5, 1.2);
  RrtConfig rc;
  rc.seed = 3;
  RrtPlanner rrt(g, rc);
  const PlanResult r = rrt.plan(start, goal);
  ASSERT_TRUE(r.ok()) << toString(r.status) << " after " << r.iterations;
  EXPECT_TRUE(r.path_W.front().isApprox(start));
  EXPECT_TRUE(r.path_W.back().isApprox(goal));
  expectClear(g, r.path_W);
  bool through = false;
  for (const auto& p : r.path_W) through |= p.x() > 2.95 && p.x() < 3.15 && p.y() > 1.05 && p.y() < 1.95;
  EXPECT_TRUE(through);
  for (std::size_t i = 1; i < r.path_W.size(); ++i) EXPECT_LE((r.path_W[i] - r.path_W[i - 1]).norm(), 0.1 + 1e-9);
  // Same seed, same path.
  RrtPlanner rrt2(g, rc);
  EXPECT_EQ(rrt2.plan(start, goal).path_W, r.path_W);
  AstarPlanner astar(g);
  const PlanResult a = astar.plan(start, goal);
  ASSERT_TRUE(a.ok()) << toString(a.status);
  expectClear(g, a.path_W);
  EXPECT_GT(a.length_m(), 3.0);
}

TEST(Planning, SealedRoomIsUnreachableWithoutHanging) {
  const Scene s = twoRooms(false);
  const OccupancyGrid g = observe(s);
  const Vec3d start(1.5, 1.5, 1.2), goal(4.6, 1.5, 1.2);
  RrtConfig rc;
  rc.max_iterations = 1500;
  RrtPlanner rrt(g, rc);
  const PlanResult r = rrt.plan(start, goal);
  EXPECT_EQ(r.status, PlanStatus::kUnreachable);
  EXPECT_EQ(r.iterations, 1500);
  EXPECT_TRUE(r.path_W.empty());
  AstarPlanner astar(g);
  EXPECT_EQ(astar.plan(start, goal).status, PlanStatus::kUnreachable);
  // A goal inside a wall or in unknown space is refused at once.
  EXPECT_EQ(rrt.plan(start, Vec3d(3.05, 1.5, 1.2)).status, PlanStatus::kGoalBlocked);
}

TEST(TrajectorySmoother, EveryStepObeysBothLimits) {
  std::mt19937 rng(21);
  std::uniform_real_distribution<double> U(-1, 1);
  for (int trial = 0; trial < 300; ++trial) {
    std::vector<Vec3d> path{Vec3d(U(rng), U(rng), 1 + U(rng) * 0.3)};
    const int n = 1 + static_cast<int>(rng() % 60);
    for (int i = 0; i < n; ++i) path.push_back(path.back() + 0.12 * Vec3d(U(rng), U(rng), 0.3 * U(rng)));
    if (trial % 10 == 0) path.resize(1);  // rotate in place
    const Eigen::Quaterniond q0 = Eigen::Quaterniond::UnitRandom(), q1 = Eigen::Quaterniond::UnitRandom();
    const auto poses = smoothTrajectory(path, q0, q1);
    ASSERT_FALSE(poses.empty());
    Vec3d prev_p = path.front();
    Eigen::Quaterniond prev_q = q0;
    for (const Pose& T : poses) {
      const Vec3d p = T.translation().cast<double>();
      const Eigen::Quaterniond q(T.linear().cast<double>());
      ASSERT_LE((p - prev_p).norm(), 0.10 + 1e-5) << "trial " << trial;
      ASSERT_LE(prev_q.angularDistance(q) * 180 / std::numbers::pi, 10.0 + 1e-3)
          << "trial " << trial << " poses " << poses.size() << " path " << path.size() << " at " << (&T - &poses[0]);
      prev_p = p;
      prev_q = q;
    }
    EXPECT_LT((poses.back().translation().cast<double>() - path.back()).norm(), 1e-5);
    EXPECT_LT(Eigen::Quaterniond(poses.back().linear().cast<double>()).angularDistance(q1), 1e-3);
  }
}

TEST(TrajectorySmoother, LongPathsFaceTheDirectionOfTravel) {
  std::vector<Vec3d> path;
  for (int i = 0; i <= 50; ++i) path.emplace_back(0.1 * i, 0, 1.2);
  const Eigen::Quaterniond q0(lookAt(Vec3f::Zero(), Vec3f(0, 1, 0)).linear().cast<double>());
  const Eigen::Quaterniond q1(lookAt(Vec3f::Zero(), Vec3f(0, -1, 0)).linear().cast<double>());
  const auto poses = smoothTrajectory(path, q0, q1);
  ASSERT_EQ(poses.size(), 50u);
  // Mid-path the camera looks along +x (its z axis), after turning over 18 steps.
  EXPECT_TRUE(poses[25].linear().col(2).isApprox(Vec3f(1, 0, 0), 1e-4f));
  EXPECT_FALSE(poses[10].linear().col(2).isApprox(Vec3f(1, 0, 0), 1e-3f));
  EXPECT_TRUE(poses[17].linear().col(2).isApprox(Vec3f(1, 0, 0), 1e-4f));
}
