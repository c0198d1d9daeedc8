#include "occamview/planning/astar_planner.h"

#include <cmath>
#include <limits>
#include <queue>

#include "occamview/core/error.h"
#include "occamview/occupancy/distance_field.h"
#include "occamview/planning/planner_registry.h"

namespace occamview {

AstarPlanner::AstarPlanner(const OccupancyGrid& grid, AstarConfig config) : grid_(grid), config_(config) {
  if (!(config_.preferred_clearance_m > 0)) throw ConfigError("astar: preferred_clearance_m must be > 0");
}

PlanResult AstarPlanner::plan(const Vec3d& start, const Vec3d& goal) {
  PlanResult r;
  const CollisionChecker cc(grid_, config_.collision, start);
  if (const PlanStatus e = endpointStatus(cc, start, goal); e != PlanStatus::kSuccess) {
    r.status = e;
    return r;
  }
  const VoxelIndex sv = grid_.voxelAt(start), gv = grid_.voxelAt(goal);
  if (!grid_.inBounds(sv) || !grid_.inBounds(gv)) {
    r.status = PlanStatus::kUnreachable;
    return r;
  }
  const ClearanceField field(grid_);
  const std::size_t n = grid_.numVoxels();
  std::vector<float> g(n, std::numeric_limits<float>::infinity());
  std::vector<std::int32_t> came(n, -1);
  std::vector<std::int8_t> passable(n, -1);  // lazily evaluated: centre collision-free
  auto ok = [&](std::size_t i) {
    if (passable[i] < 0) passable[i] = cc.pointFree(grid_.center(grid_.fromLinear(i))) ? 1 : 0;
    return passable[i] == 1;
  };
  const double s = grid_.voxelSize();
  auto h = [&](const VoxelIndex& v) { return static_cast<float>((grid_.center(v) - grid_.center(gv)).norm()); };
  using Entry = std::pair<float, std::uint32_t>;
  std::priority_queue<Entry, std::vector<Entry>, std::greater<>> open;
  const std::size_t si = grid_.linear(sv), gi = grid_.linear(gv);
  g[si] = 0;
  open.push({h(sv), static_cast<std::uint32_t>(si)});
  std::size_t expansions = 0;
  bool found = false;
  while (!open.empty() && expansions < config_.max_expansions) {
    const auto [f, ci] = open.top();
    open.pop();
    const VoxelIndex c = grid_.fromLinear(ci);
    if (f > g[ci] + h(c) + 1e-4f) continue;  // stale
    ++expansions;
    if (ci == gi) {
      found = true;
      break;
    }
    for (int dz = -1; dz <= 1; ++dz) {
      for (int dy = -1; dy <= 1; ++dy) {
        for (int dx = -1; dx <= 1; ++dx) {
          if ((dx | dy | dz) == 0) continue;
          const VoxelIndex nb{c.x + dx, c.y + dy, c.z + dz};
          if (!grid_.inBounds(nb)) continue;
          const std::size_t ni = grid_.linear(nb);
          if (ni != gi && !ok(ni)) continue;
          const double len = s * std::sqrt(static_cast<double>(dx * dx + dy * dy + dz * dz));
          const double clr = field.values()[ni];
          const double pen = 1.0 + config_.clearance_weight * std::max(0.0, 1.0 - clr / config_.preferred_clearance_m);
          const float ng = g[ci] + static_cast<float>(len * pen);
          if (ng < g[ni]) {
            g[ni] = ng;
            came[ni] = static_cast<std::int32_t>(ci);
            open.push({ng + h(nb), static_cast<std::uint32_t>(ni)});
          }
        }
      }
    }
  }
  r.iterations = static_cast<int>(expansions);
  if (!found) {
    r.status = PlanStatus::kUnreachable;
    return r;
  }
  std::vector<Vec3d> rev{goal};
  for (std::int32_t k = came[gi]; k >= 0 && static_cast<std::size_t>(k) != si; k = came[k]) {
    rev.push_back(grid_.center(grid_.fromLinear(static_cast<std::size_t>(k))));
  }
  rev.push_back(start);
  r.path_W.assign(rev.rbegin(), rev.rend());
  r.status = PlanStatus::kSuccess;
  return r;
}

}  // namespace occamview

namespace occamview {

std::unique_ptr<PathPlanner> makeAstarPlanner(const PlannerSetup& setup);
std::unique_ptr<PathPlanner> makeAstarPlanner(const PlannerSetup& setup) {
  AstarConfig c;
  c.collision = setup.rrt.collision;
  return std::make_unique<AstarPlanner>(*setup.grid, c);
}

}  // namespace occamview
