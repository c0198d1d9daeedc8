#pragma once
// TUM trajectory files: one pose a line, "t tx ty tz qx qy qz qw", '#' starts a comment.

#include <string>
#include <vector>

#include "occamview/core/pose.h"

namespace occamview {

struct StampedPose {
  double t = 0;
  Pose T_W_C = Pose::Identity();
};

/// Throws IoError / FormatError naming the file and line.
std::vector<StampedPose> readTumTrajectory(const std::string& path);
/// Atomic write (temporary file, then rename).
void writeTumTrajectory(const std::string& path, const std::vector<StampedPose>& poses);

}  // namespace occamview
