#include "occamview/planning/planner_registry.h"

namespace occamview {

// One OCCAMVIEW_REGISTER line a strategy (core/registry.h); the factory lives in its own file.
PlannerRegistry& plannerRegistry() {
  static PlannerRegistry registry = [] {
    PlannerRegistry r("planner", "");
    OCCAMVIEW_REGISTER(r, "rrt", makeRrtPlanner, "ActiveGAMER's RRT, the rrt.* settings")
    OCCAMVIEW_REGISTER(r, "astar", makeAstarPlanner, "clearance-aware A* over voxel centres, the rrt.* collision rule")
    return r;
  }();
  return registry;
}

}  // namespace occamview
