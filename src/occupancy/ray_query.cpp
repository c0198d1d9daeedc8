#include "occamview/occupancy/ray_query.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace occamview {

// The walk of traverseSegment (internal/traverse_impl.h): the same start (startSegmentWalk) and
// the same steps — t_max accumulated by t_delta, the tie tolerance — so it visits the same voxels;
// only the bookkeeping differs. The axis update is branch-free (which axes step is
// data-dependent and unpredictable; adding 0.0 or 0 to an axis that does not step leaves it
// bit-for-bit unchanged) and the voxel is tracked as a linear index into the label array.
std::optional<VoxelIndex> firstOccupied(const OccupancyGrid& grid, const Vec3d& a, const VoxelIndex& target) {
  SegmentWalkStart w;
  if (!startSegmentWalk(grid, a, grid.center(target), w)) return std::nullopt;
  const Vec3i dims = grid.dims();
  int* idx = w.idx;
  const int* step = w.step;
  double* t_max = w.t_max;
  const double* t_delta = w.t_delta;
  const double t1 = w.t1;
  const std::ptrdiff_t stride[3] = {1, dims.x(), static_cast<std::ptrdiff_t>(dims.x()) * dims.y()};
  const std::ptrdiff_t lin_step[3] = {step[0] * stride[0], step[1] * stride[1], step[2] * stride[2]};
  const VoxelIndex own_v = grid.voxelAt(a);
  const std::ptrdiff_t own = grid.inBounds(own_v) ? static_cast<std::ptrdiff_t>(grid.linear(own_v)) : -1;
  const auto tgt = static_cast<std::ptrdiff_t>(grid.linear(target));
  std::ptrdiff_t lin = idx[0] * stride[0] + idx[1] * stride[1] + idx[2] * stride[2];
  const std::uint8_t* labels = grid.raw().data();
  const auto occ = static_cast<std::uint8_t>(VoxelState::kOccupied);
  while (true) {
    if (lin == tgt) return std::nullopt;  // reached: the target itself never blocks
    if (labels[lin] == occ && lin != own) return grid.fromLinear(static_cast<std::size_t>(lin));
    const double tm = std::min({t_max[0], t_max[1], t_max[2]});
    if (tm > t1) return std::nullopt;
    const double tie = 1e-12 * std::max(1.0, std::abs(tm));
    bool out = false;
    for (int k = 0; k < 3; ++k) {
      const bool m = t_max[k] <= tm + tie;
      idx[k] += m ? step[k] : 0;
      lin += m ? lin_step[k] : 0;
      t_max[k] += m ? t_delta[k] : 0.0;
      out |= static_cast<unsigned>(idx[k]) >= static_cast<unsigned>(dims[k]);
    }
    if (out) return std::nullopt;
  }
}

}  // namespace occamview
