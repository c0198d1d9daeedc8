// episode_bench: wall time per phase of whole geometric f200 episodes (evaluation at the five
// budgets included) on a single room and on the Studio home. Prints a table; median over
// --repetitions runs. Each scene's episodes share a fresh evaluation cache, as a sweep's do: the
// first episode of a scene is cold (its row says "cold"), the median of the others is warm; with
// --no-cache every episode prepares its evaluation.
// Usage: episode_bench [--threads N] [--repetitions R] [--method M] [--no-cache] [--scene home[/room]]...

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "bench_stats.h"
#include "occamview/core/memory.h"
#include "occamview/episode/episode.h"
#include "occamview/scene/sh3d_importer.h"

using namespace occamview;

namespace {

using bench::median;

struct BenchOptions {
  int threads = 2, reps = 1;
  std::string method = "geometric";
  std::vector<std::string> scenes;
  bool cache = true;
};

// nullopt (after the usage line) when the arguments are not understood.
std::optional<BenchOptions> parseArgs(int argc, char** argv) {
  BenchOptions o;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--threads" && i + 1 < argc)
      o.threads = std::atoi(argv[++i]);
    else if (a == "--repetitions" && i + 1 < argc)
      o.reps = std::max(1, std::atoi(argv[++i]));
    else if (a == "--scene" && i + 1 < argc)
      o.scenes.push_back(argv[++i]);
    else if (a == "--method" && i + 1 < argc)
      o.method = argv[++i];
    else if (a == "--no-cache")
      o.cache = false;
    else {
      std::fprintf(stderr,
                   "usage: episode_bench [--threads N] [--repetitions R] [--method geometric|occamview] [--no-cache] "
                   "[--scene home[/room]]...\n");
      return std::nullopt;
    }
  }
  if (o.scenes.empty()) o.scenes = {"2BedroomApartment/Living room", "Studio"};
  return o;
}

// The phase times of every repetition of one scene, in the table's units.
struct PhaseSamples {
  std::vector<double> tot, setup, render, occ, map, ig, plan, ev, out, sel, det, detector, prox, bounds, exact, backbone, ratio,
      ratio_nd, with_map;
  int steps = 0;
  double cr = 0;

  void add(const EpisodeResult& res, double total_s) {
    tot.push_back(total_s);
    const PhaseTimes& t = res.times;
    setup.push_back(t.setup);
    render.push_back(t.render);
    occ.push_back(t.occupancy);
    map.push_back(t.mapping);
    ig.push_back(t.info_gain);
    plan.push_back(t.planning);
    ev.push_back(t.evaluation);
    out.push_back(t.output);
    steps = std::max(1, t.planning_steps);
    sel.push_back(1e3 * t.selection / steps);
    det.push_back(1e3 * t.detection / steps);
    detector.push_back(1e3 * t.detector / steps);
    prox.push_back(1e3 * t.select_proxies / steps);
    bounds.push_back(1e3 * t.select_bounds / steps);
    exact.push_back(1e3 * t.select_exact / steps);
    backbone.push_back(1e3 * (t.candidates + t.info_gain + t.planning - t.selection) / steps);
    ratio.push_back(100.0 * sel.back() / std::max(1e-12, backbone.back()));  // per episode, then the median
    // Memory update + proxies + AC + selection without the detector's own run (a stand-in here; a
    // learned detector's inference is not part of the selection).
    ratio_nd.push_back(100.0 * (sel.back() - detector.back()) / std::max(1e-12, backbone.back()));
    with_map.push_back(1e3 * (t.candidates + t.info_gain + t.planning - t.selection + t.planning_frame_mapping) / steps);
    cr = res.budgets.back().metrics.observable.completion_ratio_pct;
  }

  void printRow(const std::string& spec) const {
    std::printf(
        "| %s | %.1f | %.1f | %.2f | %.2f | %.1f | %.2f | %.2f | %.2f | %.2f | %.1f | %d | %.2f | %.2f | %.2f | %.2f | %.2f | "
        "%.2f | %.2f | %.1f | %.1f | %.1f |\n",
        spec.c_str(), median(tot), median(setup), median(render), median(occ), median(map), median(ig), median(plan), median(ev),
        median(out), cr, steps, median(sel), median(det), median(detector), median(prox), median(bounds), median(exact),
        median(backbone), median(ratio), median(ratio_nd), median(with_map));
  }
};

}  // namespace

int main(int argc, char** argv) {
  keepLargeAllocationsInHeap();
  const std::optional<BenchOptions> o = parseArgs(argc, argv);
  if (!o) return 2;
  const std::string jar = Sh3dLibrary::defaultJarPath();
  if (!std::filesystem::exists(jar)) {
    std::fprintf(stderr, "episode_bench: Sweet Home 3D jar absent at %s (run scripts/setup)\n", jar.c_str());
    return 1;
  }
  const Sh3dLibrary lib(jar);
  std::printf("%s f200 episode, budgets 40..200 evaluated, %d threads, median of %d\n", o->method.c_str(), o->threads, o->reps);
  std::printf(
      "| scene | total s | setup | render | occupancy | mapping | IG | planning | evaluation | output | C.R. obs f200 %% |"
      " steps | selection ms/step | of it: detection + memory | of that: the detector's run | proxies | AC bounds | exact AC |"
      " backbone step ms (candidates + IG + path) |"
      " selection / backbone %% | selection less the detector's run / backbone %% | + planning-frame mapping ms |\n");
  std::printf("|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n");
  for (const auto& spec : o->scenes) {
    const auto slash = spec.find('/');
    Sh3dImportOptions opt;
    const std::string home = spec.substr(0, slash);
    if (slash != std::string::npos) opt.room = spec.substr(slash + 1);
    const Scene scene = lib.importHome(home, opt);
    PhaseSamples cold, warm;
    const auto cache_dir = std::filesystem::temp_directory_path() / "occamview-episode-bench-cache";
    std::filesystem::remove_all(cache_dir);
    for (int r = 0; r < o->reps; ++r) {
      EpisodeConfig cfg;
      cfg.num_threads = o->threads;
      cfg.method = o->method;
      const auto dir = std::filesystem::temp_directory_path() / ("occamview-episode-bench-" + std::to_string(r));
      std::filesystem::remove_all(dir);
      Episode e(scene, cfg, dir.string());
      CacheOptions cache;
      cache.enabled = o->cache;
      cache.dir = cache_dir.string();
      e.setCache(cache);
      const auto t0 = std::chrono::steady_clock::now();
      const EpisodeResult res = e.run();
      (r == 0 && o->cache ? cold : warm).add(res, std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
      std::filesystem::remove_all(dir);
    }
    std::filesystem::remove_all(cache_dir);
    if (!cold.tot.empty()) cold.printRow(spec + " (cold)");
    if (!warm.tot.empty()) warm.printRow(spec + (o->cache ? " (warm)" : " (no cache)"));
    std::fflush(stdout);
  }
  return 0;
}
