#pragma once
// The path planners, by the name `planner` gives them: one file each under src/planning/ and one
// OCCAMVIEW_REGISTER line in planner_registry.cpp.

#include "occamview/core/registry.h"
#include "occamview/occupancy/occupancy_grid.h"
#include "occamview/planning/path_planner.h"
#include "occamview/planning/rrt_planner.h"

namespace occamview {

/// What a planner is built from: the grid it plans in (it must outlive the planner; the planner
/// reads its current states at every plan()) and the rrt.* settings (seed, budget, collision rule;
/// the collision rule is every planner's).
struct PlannerSetup {
  const OccupancyGrid* grid = nullptr;
  RrtConfig rrt;
};

using PlannerRegistry = Registry<PathPlanner, PlannerSetup>;

/// Every built-in planner: rrt, astar.
/// One registry in the process (a function-local static of libOccamView, built with the built-ins on
/// first use, so no static-initialisation order matters); a program adds its own with OCCAMVIEW_REGISTER.
PlannerRegistry& plannerRegistry();

}  // namespace occamview
