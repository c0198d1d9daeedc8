// selection_bench: the OccamView selection on planning steps dumped by an episode
// (`occamview run --method occamview --dump-planning DIR`), without the episode around it.
// Per step: the whole select() with occamview.prune on (exact AC only at the positions the choice
// needs) and off (AC at every candidate), fresh selectors (no per-step cache). Medians of
// --repetitions, the two interleaved.
// Usage: selection_bench [--repetitions R] [--threads N] step_*.json...

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <string>
#include <vector>

#include "occamview/core/error.h"
#include "occamview/episode/planning_dump.h"

using namespace occamview;

namespace {

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

template <typename F>
double timeMs(F&& f) {
  const auto t0 = std::chrono::steady_clock::now();
  f();
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace

int main(int argc, char** argv) {
  int reps = 3, threads = 1;
  std::vector<std::string> files;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--repetitions" && i + 1 < argc) reps = std::max(1, std::atoi(argv[++i]));
    else if (a == "--threads" && i + 1 < argc) threads = std::atoi(argv[++i]);
    else if (!a.empty() && a[0] != '-') files.push_back(a);
    else {
      std::fprintf(stderr, "usage: selection_bench [--repetitions R] [--threads N] step_*.json...\n");
      return 2;
    }
  }
  if (files.empty()) {
    std::fprintf(stderr, "selection_bench: no dump files (occamview run --method occamview --dump-planning DIR)\n");
    return 2;
  }
  std::printf("OccamView selection per planning step, %d thread(s), median of %d\n", threads, reps);
  std::printf("| step | candidates | positions | positions walked | proxy voxels | select ms (prune) | select ms (exhaustive) | ratio |\n"
              "|---|---:|---:|---:|---:|---:|---:|---:|\n");
  try {
    for (const auto& file : files) {
      PlanningDump d = loadPlanningDump(file);
      std::vector<double> t_select, t_exhaustive;
      double walked = 0;
      for (int r = 0; r < reps; ++r) {
        for (const bool prune : {true, false}) {
          OccamViewConfig cfg = d.config;
          cfg.prune = prune;
          OccamViewSelector sel(cfg, threads);  // fresh: no per-step cache
          Selection out;
          (prune ? t_select : t_exhaustive).push_back(timeMs([&] {
            out = sel.select(SelectionContext{d.grid, d.camera, &d.memory, Pose::Identity(), d.frame}, d.candidates);
          }));
          for (const auto& [k, v] : out.scores) if (prune && k == "ac_positions") walked = v;
        }
      }
      std::map<std::array<float, 3>, int> positions;
      for (const auto& c : d.candidates) {
        const Vec3f t = c.T_W_C.translation();
        positions[{t.x(), t.y(), t.z()}] = 1;
      }
      std::size_t voxels = 0;
      for (const auto& p : extractProxies(d.memory, d.grid, d.config.proxy)) voxels += p.weight >= d.config.tau_conf ? p.voxels.size() : 0;
      const std::string name = file.substr(file.find_last_of('/') + 1);
      std::printf("| %s | %zu | %zu | %.0f | %zu | %.1f | %.1f | %.2f |\n", name.c_str(), d.candidates.size(), positions.size(), walked,
                  voxels, median(t_select), median(t_exhaustive), median(t_exhaustive) / std::max(1e-9, median(t_select)));
    }
  } catch (const Error& e) {
    std::fprintf(stderr, "selection_bench: %s\n", e.what());
    return 1;
  }
  return 0;
}
