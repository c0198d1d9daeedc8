#pragma once

#include "occamview/core/camera.h"
#include "occamview/core/image.h"
#include "occamview/core/pose.h"

namespace occamview {

/// One RGB-D frame as the simulator produces it: every frame costs one unit of budget.
struct Frame {
  ImageRgb8 rgb;                  ///< [H, W, 3]
  DepthImage depth;               ///< [H, W], z-depth in metres, 0 where the ray hit nothing
  InstanceImage instance;         ///< [H, W], instance id of the hit triangle, -1 where nothing was hit
  Pose T_W_C = Pose::Identity();  ///< camera-to-world pose the frame was taken at
  PinholeCamera camera;
};

}  // namespace occamview
