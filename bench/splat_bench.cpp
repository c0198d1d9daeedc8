// Splatting benchmarks: a realistic map of 1e5 isotropic Gaussians on the surfaces of the analytic
// box room (back-projected from depth renders, radius = depth / f as densification makes them),
// rendered at 170x300 from inside the room.
//   build/bench/splat_bench --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
// Counters: ns_per_pair = wall time / Gaussian-pixel pairs evaluated (a pair is evaluated when the
// compositing loop computes that Gaussian's power at that pixel: the pixel is live and its row
// within the entry's row_reach); ns_per_listed_pair = wall time / pairs of a live pixel and any
// entry of its tile list, which is what a tile loop without the row bound evaluates (the count
// earlier versions of this kernel, and the reference CUDA rasteriser's tile loop, divide by).

#include <benchmark/benchmark.h>

#include <cmath>
#include <numbers>
#include <random>

#include "occamview/scene/primitives.h"
#include "occamview/sim/simulator.h"
#include "occamview/splat/adam.h"
#include "occamview/splat/gaussian_map.h"
#include "occamview/splat/loss.h"
#include "occamview/splat/rasterizer.h"

using namespace occamview;

namespace {

struct Fixture {
  GaussianMap map;
  Frame view;
  std::vector<float> gt_rgb;
};

const Fixture& fixture() {
  static const Fixture f = [] {
    Fixture fx;
    const Scene s = makeBoxRoom();
    Simulator sim(s);
    std::mt19937 rng(1);
    std::uniform_real_distribution<float> U(0, 1);
    const PinholeCamera cam = sim.config().camera;
    while (fx.map.size() < 100000) {
      const float a = U(rng) * 2 * static_cast<float>(std::numbers::pi);
      const Pose T = lookAt(Vec3f(2, 1.5f, 1.3f), Vec3f(std::cos(a), std::sin(a), U(rng) - 0.6f));
      const Frame fr = sim.render(T);
      for (int k = 0; k < 2000 && fx.map.size() < 100000; ++k) {
        const int u = static_cast<int>(U(rng) * (cam.width - 1)), v = static_cast<int>(U(rng) * (cam.height - 1));
        const float d = fr.depth.at(u, v);
        if (!(d > 0)) continue;
        const Vec3f p = T * cam.unproject(Vec2f(static_cast<float>(u), static_cast<float>(v)), d);
        fx.map.add(p, std::log(d / 75.f), 0.f,
                   Vec3f(fr.rgb.at(u, v, 0) / 255.f, fr.rgb.at(u, v, 1) / 255.f, fr.rgb.at(u, v, 2) / 255.f));
      }
    }
    fx.view = sim.render(lookAt(Vec3f(1.2f, 1.0f, 1.4f), Vec3f(1, 0.6f, -0.3f)));
    fx.gt_rgb.resize(fx.view.rgb.size());
    for (std::size_t i = 0; i < fx.gt_rgb.size(); ++i) fx.gt_rgb[i] = fx.view.rgb.data()[i] / 255.f;
    return fx;
  }();
  return f;
}

GaussianParams<float> paramsOf(const GaussianMap& m) { return gaussianParams(m); }

// Wall nanoseconds per one of `count` things done over all iterations.
benchmark::Counter nsPer(std::uint64_t count) {
  return benchmark::Counter(static_cast<double>(count) * 1e-9, benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}

RasterConfig threads(int n) {
  RasterConfig c;
  c.num_threads = n;
  return c;
}

void BM_Forward(benchmark::State& state) {
  const Fixture& fx = fixture();
  const Rasterizer<float> r(threads(static_cast<int>(state.range(0))));
  std::uint64_t pairs = 0, listed = 0;
  for (auto _ : state) {
    const auto out = r.forward(paramsOf(fx.map), fx.view.camera, fx.view.T_W_C);
    pairs += out.pairs_evaluated;
    listed += out.pairs_listed;
  }
  state.counters["ns_per_pair"] = nsPer(pairs);
  state.counters["ns_per_listed_pair"] = nsPer(listed);
  state.counters["pairs_per_frame"] = static_cast<double>(pairs) / static_cast<double>(state.iterations());
}
BENCHMARK(BM_Forward)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_Backward(benchmark::State& state) {
  const Fixture& fx = fixture();
  const Rasterizer<float> r(threads(static_cast<int>(state.range(0))));
  const auto g = paramsOf(fx.map);
  const auto out = r.forward(g, fx.view.camera, fx.view.T_W_C);
  const auto loss =
      mappingLoss(out.color, out.depth, fx.gt_rgb, fx.view.depth.values(), fx.view.camera.width, fx.view.camera.height);
  std::uint64_t pairs = 0, listed = 0;
  for (auto _ : state) {
    std::uint64_t p = 0, l = 0;
    const auto gr = r.backward(g, fx.view.camera, fx.view.T_W_C, out, loss.d_color, loss.d_depth, {}, &p, &l);
    benchmark::DoNotOptimize(gr.means.data());
    pairs += p;
    listed += l;
  }
  state.counters["ns_per_pair"] = nsPer(pairs);
  state.counters["ns_per_listed_pair"] = nsPer(listed);
}
BENCHMARK(BM_Backward)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_Loss(benchmark::State& state) {
  const Fixture& fx = fixture();
  const auto out = Rasterizer<float>().forward(paramsOf(fx.map), fx.view.camera, fx.view.T_W_C);
  for (auto _ : state) {
    const auto loss =
        mappingLoss(out.color, out.depth, fx.gt_rgb, fx.view.depth.values(), fx.view.camera.width, fx.view.camera.height);
    benchmark::DoNotOptimize(loss.total);
  }
}
BENCHMARK(BM_Loss)->Unit(benchmark::kMillisecond)->UseRealTime();

// One mapping call: 15 iterations of render + loss + backward + Adam over all 1e5 Gaussians.
void BM_MappingCall(benchmark::State& state) {
  const Fixture& fx = fixture();
  const Rasterizer<float> r(threads(static_cast<int>(state.range(0))));
  for (auto _ : state) {
    state.PauseTiming();
    GaussianMap m;
    m.copyFrom(fx.map);
    state.ResumeTiming();
    Adam adam({{&m.means, 1e-4}, {&m.rgb, 2.5e-3}, {&m.opacity_logits, 0.05}, {&m.log_scales, 1e-3}});
    // As Mapper::optimise runs it: the buffers of the call reused by its iterations.
    RenderOutput<float> out;
    LossResult<float> loss;
    GaussianGrads<float> gr;
    const int threads = static_cast<int>(state.range(0));
    for (int it = 0; it < 15; ++it) {
      const auto g = paramsOf(m);
      r.forward(g, fx.view.camera, fx.view.T_W_C, out);
      mappingLoss(out.color, out.depth, fx.gt_rgb, fx.view.depth.values(), fx.view.camera.width, fx.view.camera.height, {},
                  threads, loss);
      r.backward(g, fx.view.camera, fx.view.T_W_C, out, loss.d_color, loss.d_depth, {}, gr);
      adam.step({&gr.means, &gr.rgb, &gr.opacity_logits, &gr.log_scales}, threads);
    }
  }
}
BENCHMARK(BM_MappingCall)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(3);

void BM_Coverage43x75(benchmark::State& state) {
  const Fixture& fx = fixture();
  const Rasterizer<float> r(threads(1));
  const PinholeCamera cam = PinholeCamera::fromHfov(75, 43, std::numbers::pi / 2);
  for (auto _ : state) {
    const auto c = r.coverage(paramsOf(fx.map), cam, fx.view.T_W_C);
    benchmark::DoNotOptimize(c.data());
  }
}
BENCHMARK(BM_Coverage43x75)->Unit(benchmark::kMillisecond)->UseRealTime();

// One view against a map whose coverage terms were prepared once (how candidate scoring uses it).
void BM_Coverage43x75Prepared(benchmark::State& state) {
  const Fixture& fx = fixture();
  const Rasterizer<float> r(threads(1));
  const PinholeCamera cam = PinholeCamera::fromHfov(75, 43, std::numbers::pi / 2);
  const auto cache = r.prepareCoverage(paramsOf(fx.map));
  for (auto _ : state) {
    const auto c = r.coverageViews(paramsOf(fx.map), cam, {fx.view.T_W_C}, &cache);
    benchmark::DoNotOptimize(c.data());
  }
}
BENCHMARK(BM_Coverage43x75Prepared)->Unit(benchmark::kMillisecond)->UseRealTime();

// A stage-1 candidate location: 15 view directions from one position (Fibonacci sphere), sharing
// the per-Gaussian terms. Reports ms per view.
void BM_Coverage43x75x15Views(benchmark::State& state) {
  const Fixture& fx = fixture();
  const Rasterizer<float> r(threads(1));
  const PinholeCamera cam = PinholeCamera::fromHfov(75, 43, std::numbers::pi / 2);
  std::vector<Pose> poses;
  const Vec3f eye = fx.view.T_W_C.translation();
  for (int k = 0; k < 15; ++k) {
    const double z = 1 - (2 * k + 1) / 15.0, rad = std::sqrt(1 - z * z), phi = k * std::numbers::pi * (3 - std::sqrt(5.0));
    const Vec3f dir(static_cast<float>(rad * std::cos(phi)), static_cast<float>(rad * std::sin(phi)), static_cast<float>(z));
    poses.push_back(lookAt(eye, dir, std::abs(dir.z()) > 0.99f ? Vec3f::UnitX() : Vec3f::UnitZ()));
  }
  const auto cache = r.prepareCoverage(paramsOf(fx.map));  // once per planning step
  for (auto _ : state) {
    const auto c = r.coverageViews(paramsOf(fx.map), cam, poses, &cache);
    benchmark::DoNotOptimize(c.data());
  }
  state.counters["ms_per_view"] = benchmark::Counter(15e-3 * static_cast<double>(state.iterations()),
                                                     benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_Coverage43x75x15Views)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace
