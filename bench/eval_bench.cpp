// Evaluation benchmarks on 2BedroomApartment / Bedroom #1: one of the five evaluations of an
// episode, on a map like an f200 map of that room (≈ 85,000 Gaussians on the surfaces seen from 60
// random reachable views, one per depth pixel sampled, radius = depth / f).
//   build/bench/eval_bench
// Evaluate: the whole evaluate() (points, surface accuracy, the ten held-out renders) at 1 and 2
// threads. EvaluatePoints: the point metrics alone (nearest neighbours both ways, the surface
// distances). SurfaceDistance: the exact point-to-mesh distance of every reconstruction point.

#include <benchmark/benchmark.h>

#include <cmath>
#include <filesystem>
#include <iostream>
#include <map>
#include <memory>
#include <random>

#include "occamview/eval/evaluator.h"
#include "occamview/scene/sh3d_importer.h"
#include "occamview/sim/raycaster.h"
#include "occamview/sim/simulator.h"
#include "occamview/splat/gaussian_map.h"

using namespace occamview;

namespace {

struct Fixture {
  Scene scene;
  std::unique_ptr<Simulator> sim;
  std::map<int, std::unique_ptr<Evaluator>> evaluators;  // by thread count
  GaussianMap map;
};

Fixture& fixture() {
  static Fixture f = [] {
    Fixture fx;
    const std::string jar = Sh3dLibrary::defaultJarPath();
    if (!std::filesystem::exists(jar)) {
      std::cerr << "eval_bench: Sweet Home 3D jar absent at " << jar << " (run scripts/setup)\n";
      std::exit(1);
    }
    Sh3dImportOptions opt;
    opt.room = "Bedroom #1";
    fx.scene = Sh3dLibrary(jar).importHome("2BedroomApartment", opt);
    fx.sim = std::make_unique<Simulator>(fx.scene);
    return fx;
  }();
  return f;
}

const Evaluator& evaluator(int threads) {
  Fixture& fx = fixture();
  auto& ev = fx.evaluators[threads];
  if (!ev) {
    EvalConfig cfg;
    cfg.num_threads = threads;
    ev = std::make_unique<Evaluator>(fx.scene, *fx.sim, cfg);
  }
  if (fx.map.size() == 0) {
    std::mt19937_64 rng(7);
    std::mt19937 pick(1);
    std::uniform_real_distribution<float> U(0, 1);
    const PinholeCamera cam = fx.sim->config().camera;
    for (const Pose& T : randomViewPoses(ev->reachable(), 60, rng)) {
      const Frame fr = fx.sim->render(T);
      for (int k = 0; k < 1500; ++k) {
        const int u = static_cast<int>(U(pick) * (cam.width - 1)), v = static_cast<int>(U(pick) * (cam.height - 1));
        const float d = fr.depth.at(u, v);
        if (!(d > 0)) continue;
        const Vec3f p = T * cam.unproject(Vec2f(static_cast<float>(u), static_cast<float>(v)), d);
        fx.map.add(p, std::log(d / cam.fx), 2.f,
                   Vec3f(fr.rgb.at(u, v, 0) / 255.f, fr.rgb.at(u, v, 1) / 255.f, fr.rgb.at(u, v, 2) / 255.f));
      }
    }
  }
  return *ev;
}

void BM_Evaluate(benchmark::State& state) {
  const Evaluator& ev = evaluator(static_cast<int>(state.range(0)));
  const GaussianMap& map = fixture().map;
  for (auto _ : state) benchmark::DoNotOptimize(ev.evaluate(map).all.completion_ratio_pct);
  state.counters["gaussians"] = static_cast<double>(map.size());
  state.counters["gt_points"] = static_cast<double>(ev.gt().points.size());
}
BENCHMARK(BM_Evaluate)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(1.0);

void BM_EvaluatePoints(benchmark::State& state) {
  const Evaluator& ev = evaluator(static_cast<int>(state.range(0)));
  const std::vector<Vec3f> recon = thinnedCenters(fixture().map, ev.config().thin_voxel_m);
  for (auto _ : state) benchmark::DoNotOptimize(ev.evaluatePoints(recon).all.completion_ratio_pct);
  state.counters["recon_points"] = static_cast<double>(recon.size());
}
BENCHMARK(BM_EvaluatePoints)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(1.0);

void BM_SurfaceDistance(benchmark::State& state) {
  const Evaluator& ev = evaluator(1);
  const std::vector<Vec3f> recon = thinnedCenters(fixture().map, ev.config().thin_voxel_m);
  const Raycaster& rays = fixture().sim->raycaster();
  for (auto _ : state) {
    double s = 0;
    for (const Vec3f& p : recon) s += rays.surfaceDistance(p);
    benchmark::DoNotOptimize(s);
  }
  // Wall nanoseconds per point.
  state.counters["ns_per_point"] = benchmark::Counter(static_cast<double>(recon.size() * state.iterations()) * 1e-9,
                                                      benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_SurfaceDistance)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace
