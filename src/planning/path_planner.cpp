#include "occamview/planning/path_planner.h"

namespace occamview {

const char* toString(PlanStatus s) {
  switch (s) {
    case PlanStatus::kSuccess:
      return "success";
    case PlanStatus::kUnreachable:
      return "unreachable";
    case PlanStatus::kStartBlocked:
      return "start_blocked";
    case PlanStatus::kGoalBlocked:
      return "goal_blocked";
  }
  return "?";
}

double PlanResult::length_m() const {
  double l = 0;
  for (std::size_t i = 1; i < path_W.size(); ++i) l += (path_W[i] - path_W[i - 1]).norm();
  return l;
}

}  // namespace occamview
