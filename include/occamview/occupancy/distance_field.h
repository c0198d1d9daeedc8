#pragma once
// Exact Euclidean distance transforms on the grid (Felzenszwalb & Huttenlocher, 2012), and the
// planner's clearance field.

#include <vector>

#include "occamview/occupancy/occupancy_grid.h"

namespace occamview {

/// Squared distance, in voxel units, from every voxel centre to the nearest voxel centre with
/// obstacle[i] != 0 (a huge value where there is none). dims as the grid's; x fastest.
std::vector<float> squaredDistanceTransform(const std::vector<std::uint8_t>& obstacle, const Vec3i& dims);

/// Distance in metres from each voxel centre to the nearest OCC or UNK voxel centre; the outside
/// of the grid counts as unknown. Recomputed from scratch: ~tens of ms for a home (once per
/// planning step).
class ClearanceField {
 public:
  explicit ClearanceField(const OccupancyGrid& grid);
  float at(const VoxelIndex& v) const { return grid_->inBounds(v) ? dist_m_[grid_->linear(v)] : 0.f; }
  const std::vector<float>& values() const { return dist_m_; }

 private:
  const OccupancyGrid* grid_;
  std::vector<float> dist_m_;
};

}  // namespace occamview
