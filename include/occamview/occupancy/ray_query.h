#pragma once
// Visibility queries on the occupancy grid (what the OccamView selector asks).
//
// Contract. The segment runs from `origin_W` (a camera centre) to the centre of `target`. The
// voxels it passes through are those containing at least one point of the segment, in order (a
// 3D DDA, Amanatides & Woo, in double precision; where the segment crosses an edge or a corner
// exactly, the voxels that only touch it there are not visited). A voxel blocks when it is
// OCCUPIED; FREE and UNKNOWN never block. The voxel containing origin_W and the target voxel
// itself never block. Parts of the segment outside the grid pass freely (outside reads unknown).

#include <cstdint>
#include <optional>
#include <span>

#include "occamview/occupancy/occupancy_grid.h"

namespace occamview {

/// The first blocking voxel on the way to `target`, or nullopt when `target` is visible.
std::optional<VoxelIndex> firstOccupied(const OccupancyGrid& grid, const Vec3d& origin_W, const VoxelIndex& target);
inline bool isVisible(const OccupancyGrid& grid, const Vec3d& origin_W, const VoxelIndex& target) {
  return !firstOccupied(grid, origin_W, target).has_value();
}

/// visible[i] = isVisible(grid, origin_W, targets[i]) for every i; `visible` has room for
/// targets.size(). One plain loop: the exact AC it serves is well under 1 % of an episode.
void visibleFrom(const OccupancyGrid& grid, const Vec3d& origin_W, std::span<const VoxelIndex> targets, std::uint8_t* visible);

/// True when no target voxel whose centre lies in [box_min_W, box_max_W] is visible from
/// origin_W (isVisible false for each), proven without a walk: some layer of voxels across one
/// axis, strictly between the origin's voxel and every target's, is OCCUPIED wherever a segment
/// from the origin to a point of the box can cross it (the crossing's rectangle, computed from
/// the box corners at the layer's two planes, with a margin far above the walks' rounding). Every
/// walk steps through each index of that axis in turn, so it visits a voxel of the layer there.
/// False says nothing: the test is conservative (a wall with a hole in the rectangle, a
/// non-planar occluder, an origin on the grid's outer layer of voxels).
bool hiddenBehindOccupiedLayer(const OccupancyGrid& grid, const Vec3d& origin_W, const Vec3d& box_min_W, const Vec3d& box_max_W);

/// Calls visit(voxel, t_enter) for every voxel the segment a→b passes through inside the grid,
/// in order (t in [0, 1] along the segment). visit returns false to stop. This is the DDA the
/// queries and the ray-casting integrator share.
template <typename Visit>
void traverseSegment(const OccupancyGrid& grid, const Vec3d& a, const Vec3d& b, Visit&& visit);

}  // namespace occamview

#include "occamview/occupancy/internal/traverse_impl.h"
