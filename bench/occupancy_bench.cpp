// Occupancy update, ray-query and planning benchmarks on Studio.
//   build/bench/occupancy_bench --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
// The same 40 depth frames (a scripted path: a 10-step yaw sweep at each of Studio's three stored
// cameras and its start pose, 170x300) feed our projective update (one thread), our ray-casting
// update, and OctoMap's insertPointCloud at 5 cm with discretize on. Counters: frame0_ms (the
// whole frustum unknown) and median_ms over frames 1..39, per iteration.

#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <numbers>
#include <random>

#include "bench_stats.h"
#include "occamview/occupancy/integrator.h"
#include "occamview/occupancy/ray_query.h"
#include "occamview/planning/astar_planner.h"
#include "occamview/planning/rrt_planner.h"
#include "occamview/scene/sh3d_importer.h"
#include "occamview/sim/simulator.h"

#ifdef OCCAMVIEW_HAVE_OCTOMAP
#include <octomap/octomap.h>
#endif

using namespace occamview;

namespace {

using bench::mean;
using bench::median;

struct Fixture {
  Scene scene;
  std::vector<Frame> frames;
};

const Fixture& fixture() {
  static const Fixture f = [] {
    const std::string jar = Sh3dLibrary::defaultJarPath();
    if (!std::filesystem::exists(jar)) {
      std::cerr << "occupancy_bench: Sweet Home 3D jar absent at " << jar << " (run scripts/setup)\n";
      std::exit(1);
    }
    Fixture fx;
    fx.scene = Sh3dLibrary(jar).importHome("Studio");
    Simulator sim(fx.scene);
    std::vector<Vec3f> spots;
    for (const auto& c : fx.scene.cameras) {
      if (c.name != "observerCamera") spots.push_back(c.T_W_C.translation());
    }
    spots.push_back(fx.scene.start_T_W_C.translation());
    for (const auto& eye : spots) {
      for (int k = 0; k < 10; ++k) {
        const float a = static_cast<float>(2 * std::numbers::pi * k / 10);
        fx.frames.push_back(sim.render(lookAt(eye, Vec3f(std::cos(a), std::sin(a), -0.15f))));
      }
    }
    fx.frames.resize(40);
    return fx;
  }();
  return f;
}

using Clock = std::chrono::steady_clock;

void runOurs(benchmark::State& state, IntegratorType type, int threads) {
  const Fixture& fx = fixture();
  OccupancyGridConfig cfg;
  cfg.integrator = type;
  cfg.num_threads = threads;
  std::vector<double> rest, first;
  for (auto _ : state) {
    state.PauseTiming();
    OccupancyGrid grid(fx.scene.bounds_W, cfg);
    state.ResumeTiming();
    for (std::size_t i = 0; i < fx.frames.size(); ++i) {
      const auto t0 = Clock::now();
      integrateDepth(grid, fx.frames[i].depth, fx.frames[i].camera, fx.frames[i].T_W_C);
      const double ms = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
      (i == 0 ? first : rest).push_back(ms);
    }
  }
  state.counters["frame0_ms"] = median(first);
  state.counters["median_ms"] = median(rest);
  state.counters["mean_ms"] = mean(rest);
}

void BM_ProjectiveUpdate(benchmark::State& s) { runOurs(s, IntegratorType::kProjective, static_cast<int>(s.range(0))); }
void BM_RaycastUpdate(benchmark::State& s) { runOurs(s, IntegratorType::kRaycast, 1); }
BENCHMARK(BM_ProjectiveUpdate)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->Iterations(3);
BENCHMARK(BM_RaycastUpdate)->Unit(benchmark::kMillisecond)->Iterations(2);

#ifdef OCCAMVIEW_HAVE_OCTOMAP
void BM_OctomapInsertPointCloud(benchmark::State& state) {
  const Fixture& fx = fixture();
  std::vector<octomap::Pointcloud> clouds;
  for (const Frame& f : fx.frames) {
    octomap::Pointcloud pc;
    for (int v = 0; v < f.camera.height; ++v) {
      for (int u = 0; u < f.camera.width; ++u) {
        const float d = f.depth.at(u, v);
        if (!(d > 0.f)) continue;
        const Vec3f p = f.T_W_C * f.camera.unproject(Vec2f(static_cast<float>(u), static_cast<float>(v)), d);
        pc.push_back(p.x(), p.y(), p.z());
      }
    }
    clouds.push_back(pc);
  }
  std::vector<double> rest, first;
  for (auto _ : state) {
    octomap::OcTree tree(0.05);
    for (std::size_t i = 0; i < clouds.size(); ++i) {
      const Vec3f o = fx.frames[i].T_W_C.translation();
      const auto t0 = Clock::now();
      tree.insertPointCloud(clouds[i], octomap::point3d(o.x(), o.y(), o.z()), -1.0, false, true);
      const double ms = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
      (i == 0 ? first : rest).push_back(ms);
    }
  }
  state.counters["frame0_ms"] = median(first);
  state.counters["median_ms"] = median(rest);
  state.counters["mean_ms"] = mean(rest);
}
BENCHMARK(BM_OctomapInsertPointCloud)->Unit(benchmark::kMillisecond)->Iterations(1);
#endif

const OccupancyGrid& observedGrid() {
  static const OccupancyGrid g = [] {
    const Fixture& fx = fixture();
    OccupancyGrid grid(fx.scene.bounds_W, OccupancyGridConfig{});
    for (const Frame& f : fx.frames) integrateDepth(grid, f.depth, f.camera, f.T_W_C);
    return grid;
  }();
  return g;
}

// 4096 random target voxels of the observed grid, seen from the start pose.
std::vector<VoxelIndex> visibilityTargets(const OccupancyGrid& g) {
  std::mt19937 rng(1);
  const Vec3i d = g.dims();
  std::uniform_int_distribution<int> X(0, d.x() - 1), Y(0, d.y() - 1), Z(0, d.z() - 1);
  std::vector<VoxelIndex> targets(4096);
  for (auto& t : targets) t = {X(rng), Y(rng), Z(rng)};
  return targets;
}

void BM_IsVisible(benchmark::State& state) {
  const OccupancyGrid& g = observedGrid();
  const std::vector<VoxelIndex> targets = visibilityTargets(g);
  const Vec3d o = fixture().scene.start_T_W_C.translation().cast<double>();
  std::size_t k = 0, visible = 0;
  for (auto _ : state) {
    visible += isVisible(g, o, targets[k++ & 4095]);
  }
  benchmark::DoNotOptimize(visible);
  state.counters["queries/s"] = benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_IsVisible);

// The same queries, 4096 at a time through visibleFrom.
void BM_VisibleFromBatch(benchmark::State& state) {
  const OccupancyGrid& g = observedGrid();
  const std::vector<VoxelIndex> targets = visibilityTargets(g);
  const Vec3d o = fixture().scene.start_T_W_C.translation().cast<double>();
  std::vector<std::uint8_t> vis(targets.size());
  std::size_t visible = 0;
  for (auto _ : state) {
    visibleFrom(g, o, targets, vis.data());
    visible += vis[0];
  }
  benchmark::DoNotOptimize(visible);
  state.counters["queries/s"] = benchmark::Counter(static_cast<double>(state.iterations()) * 4096.0, benchmark::Counter::kIsRate);
}
BENCHMARK(BM_VisibleFromBatch);

// Cross-home path: from the Entrance camera to the Kitchen camera, through the observed space.
template <typename Planner, typename Config>
void planCrossHome(benchmark::State& state, Config cfg) {
  const OccupancyGrid& g = observedGrid();
  const Fixture& fx = fixture();
  Vec3d a = Vec3d::Zero(), b = Vec3d::Zero();
  for (const auto& c : fx.scene.cameras) {
    if (c.name == "Entrance") a = c.T_W_C.translation().cast<double>();
    if (c.name == "Kitchen") b = c.T_W_C.translation().cast<double>();
  }
  // The cameras sit at the edge of what they saw: plan between the nearest collision-free voxel
  // centres instead.
  const CollisionChecker cc(g, CollisionConfig{}, Vec3d::Constant(1e9));
  auto nearestFree = [&](const Vec3d& p) { return cc.nearestFree(p, 1.0).value_or(p); };
  a = nearestFree(a);
  b = nearestFree(b);
  int ok = 0;
  double len = 0;
  for (auto _ : state) {
    Planner p(g, cfg);
    const PlanResult r = p.plan(a, b);
    ok = r.ok();
    len = r.length_m();
  }
  state.counters["success"] = ok;
  state.counters["length_m"] = len;
  state.counters["straight_m"] = (b - a).norm();
}
void BM_RrtCrossHome(benchmark::State& s) { planCrossHome<RrtPlanner>(s, RrtConfig{}); }
void BM_AstarCrossHome(benchmark::State& s) { planCrossHome<AstarPlanner>(s, AstarConfig{}); }
BENCHMARK(BM_RrtCrossHome)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_AstarCrossHome)->Unit(benchmark::kMillisecond);

}  // namespace
