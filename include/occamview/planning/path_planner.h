#pragma once
// Path planners behind one interface. They never throw for an unreachable goal and never loop
// forever: every plan() call is bounded by its configured iteration budget.

#include <string>
#include <vector>

#include "occamview/core/pose.h"

namespace occamview {

enum class PlanStatus { kSuccess, kUnreachable, kStartBlocked, kGoalBlocked };
const char* toString(PlanStatus s);

struct PlanResult {
  PlanStatus status = PlanStatus::kUnreachable;
  std::vector<Vec3d> path_W;  ///< start … goal (both included) on success, else empty
  int iterations = 0;
  bool ok() const { return status == PlanStatus::kSuccess; }
  double length_m() const;
};

class PathPlanner {
 public:
  virtual ~PathPlanner() = default;
  virtual PlanResult plan(const Vec3d& start_W, const Vec3d& goal_W) = 0;
};

}  // namespace occamview
