#include "occamview/occupancy/ray_query.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace occamview {

// The walk of traverseSegment (internal/traverse_impl.h) with the same arithmetic in the same
// order — clipping, first voxel, t_max accumulated by t_delta, the tie tolerance — so it visits the
// same voxels; only the bookkeeping differs. The axis update is branch-free (which axes step is
// data-dependent and unpredictable; adding 0.0 or 0 to an axis that does not step leaves it
// bit-for-bit unchanged) and the voxel is tracked as a linear index into the label array.
std::optional<VoxelIndex> firstOccupied(const OccupancyGrid& grid, const Vec3d& a, const VoxelIndex& target) {
  const Vec3d b = grid.center(target);
  const double s = grid.voxelSize();
  const Vec3d lo = grid.origin_W();
  const Vec3d hi = lo + grid.dims().cast<double>() * s;
  const Vec3d d = b - a;
  double t0 = 0.0, t1 = 1.0;
  for (int k = 0; k < 3; ++k) {
    if (std::abs(d[k]) < 1e-300) {
      if (a[k] < lo[k] || a[k] >= hi[k]) return std::nullopt;
      continue;
    }
    double ta = (lo[k] - a[k]) / d[k], tb = (hi[k] - a[k]) / d[k];
    if (ta > tb) std::swap(ta, tb);
    t0 = std::max(t0, ta);
    t1 = std::min(t1, tb);
  }
  if (t0 > t1) return std::nullopt;
  const Vec3d p0 = a + t0 * d;
  const Vec3i dims = grid.dims();
  int idx[3], step[3];
  double t_max[3], t_delta[3];
  for (int k = 0; k < 3; ++k) {
    const double q = (p0[k] - lo[k]) / s;
    idx[k] = std::clamp(static_cast<int>(std::floor(q)), 0, dims[k] - 1);
    if (d[k] > 0) {
      step[k] = 1;
      t_delta[k] = s / d[k];
      t_max[k] = (lo[k] + (idx[k] + 1) * s - a[k]) / d[k];
    } else if (d[k] < 0) {
      step[k] = -1;
      t_delta[k] = -s / d[k];
      t_max[k] = (lo[k] + idx[k] * s - a[k]) / d[k];
    } else {
      step[k] = 0;
      t_delta[k] = std::numeric_limits<double>::infinity();
      t_max[k] = std::numeric_limits<double>::infinity();
    }
  }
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
