#pragma once
// The planner's free space (docs/backbone.md §6): OCC and UNK are obstacles, FREE and
// FREE-NEAR-SURFACE are traversable, the outside of the grid is unknown. A point is free when the
// distance from it to the box of every obstacle voxel is at least clearance_m.

#include <optional>

#include "occamview/occupancy/occupancy_grid.h"
#include "occamview/planning/path_planner.h"

namespace occamview {

struct CollisionConfig {
  double clearance_m = 0.05;       ///< minimum distance to any OCC/UNK voxel box
  double check_step_voxels = 0.4;  ///< segment sampling step
  /// The start is exempt from the UNK test (at t = 0 the camera's own surroundings are unknown):
  /// UNK voxels whose box lies within this distance of the start position do not count. OCC
  /// always counts. (docs/backbone.md says "the start position"; the samples right after it need
  /// the same exemption, hence a small ball rather than a point.)
  double start_unknown_exempt_m = 0.15;
};

class CollisionChecker {
 public:
  CollisionChecker(const OccupancyGrid& grid, CollisionConfig config, const Vec3d& start_W);

  /// Distance from p to the nearest obstacle voxel box, capped at clearance_m (exact within it).
  double clearance(const Vec3d& p_W) const;
  bool pointFree(const Vec3d& p_W) const { return clearance(p_W) >= config_.clearance_m; }
  /// Points every check_step_voxels along a→b (both ends included) are all free.
  bool segmentFree(const Vec3d& a_W, const Vec3d& b_W) const;
  /// The collision-free voxel centre nearest to p (searching shells of voxels outwards up to
  /// max_radius_m), or nullopt. Cameras sit at the edge of what they saw, so plans start and end
  /// at such points.
  std::optional<Vec3d> nearestFree(const Vec3d& p_W, double max_radius_m) const;
  const OccupancyGrid& grid() const { return grid_; }
  const CollisionConfig& config() const { return config_; }

 private:
  bool isObstacle(const VoxelIndex& v) const;

  const OccupancyGrid& grid_;
  CollisionConfig config_;
  Vec3d start_W_;
};

/// What every planner checks first: kStartBlocked when the start (UNK-exempt, never OCC-exempt)
/// is not free, kGoalBlocked when the goal is not, else kSuccess.
PlanStatus endpointStatus(const CollisionChecker& checker, const Vec3d& start_W, const Vec3d& goal_W);

}  // namespace occamview
