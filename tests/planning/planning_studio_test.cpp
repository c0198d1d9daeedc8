// Planning on a real Sweet Home 3D home (an integration test: not run under the sanitizers).

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <numbers>

#include "occamview/occupancy/integrator.h"
#include "occamview/planning/astar_planner.h"
#include "occamview/planning/rrt_planner.h"
#include "occamview/scene/sh3d_importer.h"
#include "occamview/sim/simulator.h"
#include "planning_test_utils.h"

using namespace occamview;
using occamview::test::expectClear;

// Through a door of a real Sweet Home 3D home, once its rooms are observed.
namespace {

OccupancyGrid observeHome(const Scene& s) {
  Simulator sim(s);
  OccupancyGridConfig cfg;
  cfg.margin_m = 0.1;
  OccupancyGrid g(s.bounds_W, cfg);
  for (const Pose& T : roomSweepPoses(s)) {
    const Frame f = sim.render(T);
    integrateDepth(g, f.depth, f.camera, T);
  }
  return g;
}

Vec3d roomPoint(const Scene& s, const std::string& name) {
  for (const auto& r : s.rooms) {
    if (r.name != name) continue;
    const Vec2f c = r.vertexCentroid();
    return Vec3d(c.x(), c.y(), r.floor_z_m + 1.5);
  }
  ADD_FAILURE() << "no room " << name;
  return Vec3d::Zero();
}

}  // namespace

TEST(Planning, ThroughTheDoorsOfStudio) {
  const std::string jar = Sh3dLibrary::defaultJarPath();
  if (!std::filesystem::exists(jar)) GTEST_SKIP() << "Sweet Home 3D jar absent at " << jar;
  Sh3dLibrary lib(jar);
  for (const bool doors_closed : {false, true}) {
    SCOPED_TRACE(doors_closed ? "doors closed" : "doors open");
    Sh3dImportOptions opt;
    opt.keep_door_models = doors_closed;
    const Scene s = lib.importHome("Studio", opt);
    const OccupancyGrid g = observeHome(s);
    const CollisionChecker cc(g, CollisionConfig{}, Vec3d::Constant(1e9));
    const auto a = cc.nearestFree(roomPoint(s, "Bathroom"), 1.0);
    const auto b = cc.nearestFree(roomPoint(s, "Bedroom"), 1.0);
    ASSERT_TRUE(a && b);
    RrtConfig rc;
    rc.seed = 1;
    rc.max_iterations = doors_closed ? 1500 : 4000;
    RrtPlanner rrt(g, rc);
    const auto t0 = std::chrono::steady_clock::now();
    const PlanResult r = rrt.plan(*a, *b);
    const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    EXPECT_LT(secs, 60.0);  // bounded: it returns, whatever the answer
    if (doors_closed) {
      EXPECT_EQ(r.status, PlanStatus::kUnreachable);  // the bathroom is sealed by its door
      continue;
    }
    ASSERT_TRUE(r.ok()) << toString(r.status);
    expectClear(g, r.path_W);
    // The path leaves the bathroom through its door: some point lies in a door's opening.
    const sh3d::Home h = lib.loadHome("Studio");
    bool through = false;
    for (const auto& p : h.pieces) {
      if (!lib.pieceIsDoor(p)) continue;
      const Vec2d c(p.x / 100, -p.y / 100);
      const Vec2d axis(std::cos(-p.angle), std::sin(-p.angle));  // the door's width axis in world xy
      for (const auto& q : r.path_W) {
        const Vec2d d = q.head<2>() - c;
        const double along = std::abs(d.dot(axis)), across = std::abs(d.x() * axis.y() - d.y() * axis.x());
        if (along < p.width / 200 && across < 0.2) through = true;
      }
    }
    EXPECT_TRUE(through);
    AstarPlanner astar(g);
    const PlanResult ar = astar.plan(*a, *b);
    ASSERT_TRUE(ar.ok()) << toString(ar.status);
    expectClear(g, ar.path_W);
  }
}
