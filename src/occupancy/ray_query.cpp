#include "occamview/occupancy/ray_query.h"

namespace occamview {

std::optional<VoxelIndex> firstOccupied(const OccupancyGrid& grid, const Vec3d& origin_W,
                                        const VoxelIndex& target) {
  const VoxelIndex own = grid.voxelAt(origin_W);
  std::optional<VoxelIndex> hit;
  traverseSegment(grid, origin_W, grid.center(target), [&](const VoxelIndex& v, double) {
    if (v == target) return false;  // reached: the target itself never blocks
    if (v != own && grid.state(v) == VoxelState::kOccupied) {
      hit = v;
      return false;
    }
    return true;
  });
  return hit;
}

}  // namespace occamview
