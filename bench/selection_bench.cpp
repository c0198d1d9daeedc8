// selection_bench: the OccamView selection on planning steps dumped by an episode
// (`occamview run --method occamview --dump-planning DIR`), without the episode around it.
// Per step: the whole select() with occamview.prune on (exact AC only at the positions the choice
// needs) and off (AC at every candidate), fresh selectors (no per-step cache). Medians of
// --repetitions, the two interleaved. Then the steps in order through one selector, as in an
// episode; --sequential-only runs that part alone (to profile it, e.g. under perf).
// Usage: selection_bench [--repetitions R] [--threads N] [--sequential-only] step_*.json...

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "bench_stats.h"
#include "occamview/core/error.h"
#include "occamview/episode/planning_dump.h"
#include "occamview/occupancy/ray_query.h"

using namespace occamview;

namespace {

using bench::median;

template <typename F>
double timeMs(F&& f) {
  const auto t0 = std::chrono::steady_clock::now();
  f();
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

struct BenchOptions {
  int reps = 3, threads = 1;
  bool sequential_only = false;
  std::vector<std::string> files;
};

// nullopt (after the usage line) when the arguments are not understood.
std::optional<BenchOptions> parseArgs(int argc, char** argv) {
  BenchOptions o;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--repetitions" && i + 1 < argc)
      o.reps = std::max(1, std::atoi(argv[++i]));
    else if (a == "--threads" && i + 1 < argc)
      o.threads = std::atoi(argv[++i]);
    else if (a == "--sequential-only")
      o.sequential_only = true;
    else if (!a.empty() && a[0] != '-')
      o.files.push_back(a);
    else {
      std::fprintf(stderr, "usage: selection_bench [--repetitions R] [--threads N] [--sequential-only] step_*.json...\n");
      return std::nullopt;
    }
  }
  return o;
}

// The ray queries of the exhaustive AC (outward test passed; frustum ignored): how many are
// blocked, and how far from its target a blocked ray meets its first occupied voxel.
struct RayStats {
  std::size_t voxels = 0, queries = 0, blocked = 0;
  std::vector<double> hit_from_target, length;
};

RayStats rayStats(const PlanningDump& d, const std::map<std::array<float, 3>, Vec3d>& positions) {
  RayStats s;
  for (const auto& p : extractProxies(d.memory, d.grid, d.config.proxy)) {
    if (p.weight < d.config.tau_conf) continue;
    s.voxels += p.voxels.size();
    for (const auto& [key, o] : positions)
      for (std::size_t v = 0; v < p.voxels.size(); ++v) {
        if (p.normals_W[v].isZero() || !((o - p.centers_W[v]).dot(p.normals_W[v]) > 0)) continue;
        ++s.queries;
        s.length.push_back((p.centers_W[v] - o).norm());
        if (const auto hit = firstOccupied(d.grid, o, p.voxels[v])) {
          ++s.blocked;
          s.hit_from_target.push_back((d.grid.center(*hit) - p.centers_W[v]).norm());
        }
      }
  }
  return s;
}

// One table row: a dumped step through fresh selectors, pruned and exhaustive, interleaved.
void benchStep(const std::string& file, const BenchOptions& o) {
  PlanningDump d = loadPlanningDump(file);
  std::vector<double> t_select, t_exhaustive;
  double walked = 0, items = 0, items_walked = 0, floor_size = 0;
  for (int r = 0; r < o.reps; ++r) {
    for (const bool prune : {true, false}) {
      OccamViewConfig cfg = d.config;
      cfg.prune = prune;
      OccamViewSelector sel(cfg, o.threads);  // fresh: no per-step cache
      Selection out;
      (prune ? t_select : t_exhaustive).push_back(timeMs([&] {
        out = sel.select(SelectionContext{d.grid, d.camera, &d.memory, Pose::Identity(), d.frame}, d.candidates);
      }));
      for (const auto& [k, v] : out.scores) {
        if (prune && k == "ac_positions") walked = v;
        if (prune && k == "ac_items") items = v;
        if (prune && k == "ac_items_walked") items_walked = v;
        if (prune && k == "floor_size") floor_size = v;
      }
    }
  }
  // Parts of the pruned select: the proxies (eq. 6-8) and the ray-free bounds of every candidate.
  std::vector<double> t_proxies, t_bound;
  for (int r = 0; r < o.reps; ++r) {
    std::vector<ObjectProxy> px;
    t_proxies.push_back(timeMs([&] { px = extractProxies(d.memory, d.grid, d.config.proxy); }));
    t_bound.push_back(timeMs([&] { proxyCoverageBound(px, d.grid, d.camera, d.candidates, d.config, o.threads); }));
  }
  std::map<std::array<float, 3>, Vec3d> positions;
  for (const auto& c : d.candidates) {
    const Vec3f t = c.T_W_C.translation();
    positions[{t.x(), t.y(), t.z()}] = t.cast<double>();
  }
  const RayStats rs = rayStats(d, positions);
  const std::string name = file.substr(file.find_last_of('/') + 1);
  std::printf(
      "| %s | %zu | %.0f | %zu | %.0f | %.0f / %.0f | %zu | %.2f | %.2f | %.2f | %.1f | %.2f | %zu | %.1f | %.2f | %.2f |\n",
      name.c_str(), d.candidates.size(), floor_size, positions.size(), walked, items_walked, items, rs.voxels, median(t_select),
      median(t_proxies), median(t_bound), median(t_exhaustive), median(t_exhaustive) / std::max(1e-9, median(t_select)),
      rs.queries, 100.0 * static_cast<double>(rs.blocked) / std::max<double>(1, static_cast<double>(rs.queries)),
      rs.length.empty() ? 0.0 : median(rs.length), rs.hit_from_target.empty() ? 0.0 : median(rs.hit_from_target));
}

// The steps in order through one selector, as in an episode (proxies of unchanged objects carried
// over), with the time of each part of select() per step.
void benchSequential(const BenchOptions& o) {
  std::vector<PlanningDump> dumps;
  for (const auto& file : o.files) dumps.push_back(loadPlanningDump(file));
  std::vector<double> total, hash, proxies, bounds, exact;
  for (int r = 0; r < o.reps; ++r) {
    SelectionProfile prof;
    OccamViewSelector sel(dumps.front().config, o.threads);
    sel.setProfile(&prof);
    for (const auto& d : dumps)
      sel.select(SelectionContext{d.grid, d.camera, &d.memory, Pose::Identity(), d.frame}, d.candidates);
    const double n = std::max(1, prof.calls);
    total.push_back(1e3 * prof.total_s / n);
    hash.push_back(1e3 * prof.hash_s / n);
    proxies.push_back(1e3 * prof.proxies_s / n);
    bounds.push_back(1e3 * prof.bounds_s / n);
    exact.push_back(1e3 * prof.exact_s / n);
  }
  std::printf(
      "\nThe %zu steps in order through one selector, ms per step (median of %d): total %.2f = cache key %.2f + proxies %.2f"
      " + bounds %.2f + exact AC %.2f + the rest %.2f\n",
      dumps.size(), o.reps, median(total), median(hash), median(proxies), median(bounds), median(exact),
      median(total) - median(hash) - median(proxies) - median(bounds) - median(exact));
}

}  // namespace

int main(int argc, char** argv) {
  const std::optional<BenchOptions> o = parseArgs(argc, argv);
  if (!o) return 2;
  if (o->files.empty()) {
    std::fprintf(stderr, "selection_bench: no dump files (occamview run --method occamview --dump-planning DIR)\n");
    return 2;
  }
  std::printf("OccamView selection per planning step, %d thread(s), median of %d\n", o->threads, o->reps);
  if (!o->sequential_only)
    std::printf(
        "| step | candidates | floor | positions | positions walked | voxels walked / in the walks | proxy voxels |"
        " select ms (prune) | of it: proxies ms | bounds ms | select ms (exhaustive) | ratio |"
        " ray queries | blocked %% | median ray m | median hit-to-target m |\n"
        "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n");
  try {
    if (!o->sequential_only)
      for (const auto& file : o->files) benchStep(file, *o);
    benchSequential(*o);
  } catch (const Error& e) {
    std::fprintf(stderr, "selection_bench: %s\n", e.what());
    return 1;
  }
  return 0;
}
