#pragma once
// A* over voxel centres of the same free space, 26-connected, clearance-aware: a voxel is
// traversable when its centre is collision-free; the step cost is its length times
// 1 + clearance_weight · max(0, 1 − clearance / preferred_clearance_m), so paths keep off walls
// where they can.

#include "occamview/occupancy/occupancy_grid.h"
#include "occamview/planning/collision_checker.h"
#include "occamview/planning/path_planner.h"

namespace occamview {

struct AstarConfig {
  CollisionConfig collision;
  double preferred_clearance_m = 0.3;
  double clearance_weight = 2.0;
  std::size_t max_expansions = 2'000'000;
};

class AstarPlanner : public PathPlanner {
 public:
  AstarPlanner(const OccupancyGrid& grid, AstarConfig config = {});
  PlanResult plan(const Vec3d& start_W, const Vec3d& goal_W) override;

 private:
  const OccupancyGrid& grid_;
  AstarConfig config_;
};

}  // namespace occamview
