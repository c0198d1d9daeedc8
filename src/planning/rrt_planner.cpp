#include "occamview/planning/rrt_planner.h"

#include <cmath>
#include <limits>

#include "occamview/core/error.h"
#include "occamview/core/rng.h"
#include "occamview/planning/planner_registry.h"

namespace occamview {

RrtPlanner::RrtPlanner(const OccupancyGrid& grid, RrtConfig config) : grid_(grid), config_(config) {
  if (!(config_.node_step_voxels > 0) || !(config_.max_extension_voxels >= config_.node_step_voxels)) {
    throw ConfigError("rrt: need 0 < node_step_voxels <= max_extension_voxels");
  }
  if (config_.max_iterations <= 0) throw ConfigError("rrt: max_iterations must be positive");
}

PlanResult RrtPlanner::plan(const Vec3d& start, const Vec3d& goal) {
  PlanResult r;
  const CollisionChecker cc(grid_, config_.collision, start);
  if (const PlanStatus e = endpointStatus(cc, start, goal); e != PlanStatus::kSuccess) {
    r.status = e;
    return r;
  }
  const double s = grid_.voxelSize();
  const double step = config_.node_step_voxels * s;
  const double max_ext = config_.max_extension_voxels * s;
  // Samples: traversable voxels (free or free-near-surface).
  std::vector<std::uint32_t> samples;
  for (std::size_t i = 0; i < grid_.numVoxels(); ++i) {
    const VoxelState st = grid_.stateLinear(i);
    if (st == VoxelState::kFree || st == VoxelState::kFreeNearSurface) samples.push_back(static_cast<std::uint32_t>(i));
  }
  std::mt19937_64 rng = rngStream(config_.seed, RngStream::kRrt, static_cast<std::uint64_t>(++calls_));
  std::vector<Vec3d> nodes{start};
  std::vector<int> parent{-1};
  auto finish = [&](int last) {
    std::vector<Vec3d> rev{goal};
    for (int k = last; k >= 0; k = parent[k]) rev.push_back(nodes[k]);
    r.path_W.assign(rev.rbegin(), rev.rend());
    r.status = PlanStatus::kSuccess;
  };
  int newest = 0;
  for (int it = 0; it < config_.max_iterations; ++it) {
    r.iterations = it + 1;
    // Straight line from the newest node to the goal first.
    if (cc.segmentFree(nodes[newest], goal)) {
      // Chain nodes every step along it so the path keeps its ~0.1 m spacing.
      const Vec3d a = nodes[newest];
      const double len = (goal - a).norm();
      const int n = static_cast<int>(std::floor(len / step));
      int last = newest;
      for (int k = 1; k <= n; ++k) {
        const Vec3d p = a + (goal - a) * (k * step / len);
        if ((goal - p).norm() < 1e-9) break;
        nodes.push_back(p);
        parent.push_back(last);
        last = static_cast<int>(nodes.size()) - 1;
      }
      finish(last);
      return r;
    }
    if (samples.empty()) break;
    std::uniform_int_distribution<std::size_t> pick(0, samples.size() - 1);
    const Vec3d target = grid_.center(grid_.fromLinear(samples[pick(rng)]));
    int nearest = 0;
    double best = std::numeric_limits<double>::infinity();
    for (std::size_t k = 0; k < nodes.size(); ++k) {
      const double d = (nodes[k] - target).squaredNorm();
      if (d < best) {
        best = d;
        nearest = static_cast<int>(k);
      }
    }
    const Vec3d from = nodes[nearest];
    const double dist = std::sqrt(best);
    if (dist < 1e-9) continue;
    const Vec3d dir = (target - from) / dist;
    const double reach = std::min(dist, max_ext);
    int last = nearest;
    for (double t = step; t <= reach + 1e-9; t += step) {
      const Vec3d p = from + dir * t;
      if (!cc.segmentFree(nodes[last], p)) break;
      nodes.push_back(p);
      parent.push_back(last);
      last = static_cast<int>(nodes.size()) - 1;
      if ((goal - p).norm() <= step + 1e-9 && cc.segmentFree(p, goal)) {
        finish(last);
        return r;
      }
    }
    if (last != nearest) newest = last;
  }
  r.status = PlanStatus::kUnreachable;
  return r;
}

}  // namespace occamview

namespace occamview {

std::unique_ptr<PathPlanner> makeRrtPlanner(const PlannerSetup& setup);
std::unique_ptr<PathPlanner> makeRrtPlanner(const PlannerSetup& setup) {
  return std::make_unique<RrtPlanner>(*setup.grid, setup.rrt);
}

}  // namespace occamview
