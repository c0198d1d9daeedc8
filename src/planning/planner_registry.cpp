#include "occamview/planning/planner_registry.h"

#include "occamview/planning/astar_planner.h"

namespace occamview {

// One line a planner: its config name, its factory and what it is.
#define OCCAMVIEW_PLANNER(name, factory, doc)                         \
  {                                                                   \
    std::unique_ptr<PathPlanner> factory(const PlannerSetup& setup);  \
    r.add(name, doc, factory);                                        \
  }

const PlannerRegistry& plannerRegistry() {
  static const PlannerRegistry registry = [] {
    PlannerRegistry r("planner", "");
    OCCAMVIEW_PLANNER("rrt", makeRrtPlanner, "ActiveGAMER's RRT, the rrt.* settings")
    OCCAMVIEW_PLANNER("astar", makeAstarPlanner, "clearance-aware A* over voxel centres, the rrt.* collision rule")
    return r;
  }();
  return registry;
}

#undef OCCAMVIEW_PLANNER

}  // namespace occamview
