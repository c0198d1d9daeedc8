#pragma once
// RRT in voxel units with ActiveGAMER's semantics (docs/backbone.md §6).

#include <cstdint>
#include <random>

#include "occamview/occupancy/occupancy_grid.h"
#include "occamview/planning/collision_checker.h"
#include "occamview/planning/path_planner.h"

namespace occamview {

struct RrtConfig {
  CollisionConfig collision;
  double node_step_voxels = 2.0;       ///< nodes every 0.1 m along an extension
  double max_extension_voxels = 20.0;  ///< one extension goes at most this far towards its sample
  int max_iterations = 4000;           ///< then the goal is reported unreachable
  std::uint64_t seed = 0;
};

/// Each iteration first tries the straight line from the newest node to the goal; then draws a
/// sample uniformly from the traversable voxels, finds the nearest node (Euclidean) and extends
/// towards the sample, adding nodes every node_step while the segment stays free. A node within
/// one step of the goal with a free segment to it ends the search. Reseeded on every plan() from
/// config.seed and a per-call counter, so a run is reproducible.
class RrtPlanner : public PathPlanner {
 public:
  RrtPlanner(const OccupancyGrid& grid, RrtConfig config = {});
  PlanResult plan(const Vec3d& start_W, const Vec3d& goal_W) override;

 private:
  const OccupancyGrid& grid_;
  RrtConfig config_;
  std::uint64_t calls_ = 0;
};

}  // namespace occamview
