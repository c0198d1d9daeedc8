#pragma once
// Path → camera poses, one per frame (docs/backbone.md §6).

#include <vector>

#include "occamview/core/pose.h"

namespace occamview {

struct SmootherConfig {
  double max_step_m = 0.10;
  double max_rotation_deg = 10.0;
  int long_path_positions = 36;  ///< above this: turn to travel, follow, turn to goal
  int turn_steps = 18;           ///< steps of each of those two turns
};

/// Turns a path (start … goal, any spacing) and the start / goal orientations into poses: the
/// positions are the path resampled to ≤ max_step (excluding the start, including the goal);
/// orientations are slerps taking the shorter way with ≤ max_rotation per step. Long paths
/// (> long_path_positions positions) turn over turn_steps to face the horizontal direction from
/// start to goal, keep it, and turn over turn_steps to the goal orientation; shorter ones do half
/// of the rotation at the start and half at the end. When more rotation steps are needed than
/// there are positions, the last position repeats (rotation in place).
std::vector<Pose> smoothTrajectory(const std::vector<Vec3d>& path_W, const Eigen::Quaterniond& q_start,
                                   const Eigen::Quaterniond& q_goal, const SmootherConfig& config = {});

}  // namespace occamview
