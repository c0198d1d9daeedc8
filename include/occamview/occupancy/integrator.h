#pragma once
// Depth-frame updates of the occupancy grid (docs/backbone.md §3).

#include "occamview/core/camera.h"
#include "occamview/core/image.h"
#include "occamview/core/pose.h"
#include "occamview/occupancy/occupancy_grid.h"

namespace occamview {

struct IntegrationStats {
  std::size_t voxels_in_range = 0;  ///< voxels of the frustum's box (projective) or traversed (raycast)
  std::size_t unknown_tested = 0;   ///< unknown voxels projected / visited
  std::size_t new_occupied = 0, new_free = 0, new_free_near_surface = 0;
};

/// Integrates one depth frame (z-depth metres, 0 = invalid) taken at T_W_C with `camera`, with
/// the grid's configured integrator. Only unknown voxels change. Deterministic at any thread count.
IntegrationStats integrateDepth(OccupancyGrid& grid, const DepthImage& depth, const PinholeCamera& camera, const Pose& T_W_C);

/// ActiveGAMER's projective rule: every unknown voxel whose centre lies in the frustum's box is
/// projected to its nearest pixel (round(u), round(v)); with d that pixel's depth and z the voxel's
/// depth: |d − z| < occupied_band → occupied; d − z > surface_dist → free, or free-near-surface when
/// its centre is within surface_dist of an occupied voxel centre; 0.05 ≤ d − z ≤ surface_dist → the
/// shell (unknown, or free-near-surface under ShellRule::kResolve); behind the surface or invalid
/// depth → unchanged.
IntegrationStats integrateProjective(OccupancyGrid& grid, const DepthImage& depth, const PinholeCamera& camera,
                                     const Pose& T_W_C);

/// Ray casting: each valid pixel's ray is walked with a 3D DDA (Amanatides & Woo) from the camera
/// centre to its surface point; the voxel holding the surface point becomes occupied; voxels on
/// the way take the projective rule's labels for their own z against the pixel's depth.
IntegrationStats integrateRaycast(OccupancyGrid& grid, const DepthImage& depth, const PinholeCamera& camera, const Pose& T_W_C);

}  // namespace occamview
