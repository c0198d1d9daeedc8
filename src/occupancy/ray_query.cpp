#include "occamview/occupancy/ray_query.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "occamview/core/aabb.h"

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
    // traverseSegment's tolerance 1e-12·max(1, |tm|) is exactly 1e-12 here: 0 ≤ tm ≤ t1 ≤ 1.
    const double thr = tm + 1e-12;
    bool out = false;
    for (int k = 0; k < 3; ++k) {
      const bool m = t_max[k] <= thr;
      idx[k] += m ? step[k] : 0;
      lin += m ? lin_step[k] : 0;
      t_max[k] += m ? t_delta[k] : 0.0;
      out |= static_cast<unsigned>(idx[k]) >= static_cast<unsigned>(dims[k]);
    }
    if (out) return std::nullopt;
  }
}

bool hiddenBehindOccupiedLayer(const OccupancyGrid& grid, const Vec3d& o, const Vec3d& bmin, const Vec3d& bmax) {
  const double s = grid.voxelSize();
  const Vec3d lo = grid.origin_W();
  const Vec3i n = grid.dims();
  auto cell = [&](double x, int k) { return static_cast<int>(std::floor((x - lo[k]) / s)); };
  // An origin on (or outside) the grid's outer layer could leave the grid on the way, where
  // nothing blocks.
  for (int k = 0; k < 3; ++k) {
    const int c = cell(o[k], k);
    if (c < 1 || c > n[k] - 2) return false;
  }
  const std::uint8_t* labels = grid.raw().data();
  const auto occ = static_cast<std::uint8_t>(VoxelState::kOccupied);
  const std::ptrdiff_t stride[3] = {1, n.x(), static_cast<std::ptrdiff_t>(n.x()) * n.y()};
  const Vec3d mid = 0.5 * (bmin + bmax);
  for (int k = 0; k < 3; ++k) {
    const int oc = cell(o[k], k), t_lo = cell(bmin[k], k), t_hi = cell(bmax[k], k);
    int first, last;  // the layers strictly between the origin's voxel and every target's
    if (t_lo > oc + 1) {
      first = oc + 1;
      last = t_lo - 1;
    } else if (t_hi < oc - 1) {
      first = t_hi + 1;
      last = oc - 1;
    } else {
      continue;
    }
    const int a = (k + 1) % 3, b = (k + 2) % 3;  // the layer's own axes
    for (int i = first; i <= last; ++i) {
      const double x0 = lo[k] + i * s, x1 = x0 + s;
      // First the voxel where the segment to the box's middle crosses the layer's near plane: in
      // free space (most layers) that already rules the layer out.
      {
        const double t = ((mid[k] > o[k] ? x0 : x1) - o[k]) / (mid[k] - o[k]);
        const int ca = cell(o[a] + t * (mid[a] - o[a]), a), cb = cell(o[b] + t * (mid[b] - o[b]), b);
        if (ca < 0 || ca >= n[a] || cb < 0 || cb >= n[b]) continue;
        if (labels[i * stride[k] + ca * stride[a] + cb * stride[b]] != occ) continue;
      }
      // The crossings of every segment o → p (p in the box) with the slab x0 ≤ x_k ≤ x1: each
      // coordinate o_a + (x − o_k)·(p_a − o_a)/(p_k − o_k) is monotone in p_a, in p_k and in x, so
      // its extremes are at the box corners and the two planes.
      double a_min = std::numeric_limits<double>::infinity(), a_max = -a_min, b_min = a_min, b_max = -a_min;
      for (int c = 0; c < 8; ++c) {
        const Vec3d p = boxCorner(bmin, bmax, c);
        for (const double x : {x0, x1}) {
          const double t = (x - o[k]) / (p[k] - o[k]);
          const double va = o[a] + t * (p[a] - o[a]), vb = o[b] + t * (p[b] - o[b]);
          a_min = std::min(a_min, va);
          a_max = std::max(a_max, va);
          b_min = std::min(b_min, vb);
          b_max = std::max(b_max, vb);
        }
      }
      // A walk's voxel holds a point of its segment to within its rounding (~1e-11 m: t to
      // 1e-12, the tie tolerance, over at most the grid's diagonal), far inside the margin eps.
      // The crossings lie inside the grid (the origin and the centres are), so the margin is
      // clipped to it.
      const double eps = 1e-4 * s;
      if (cell(a_min, a) < 0 || cell(a_max, a) >= n[a] || cell(b_min, b) < 0 || cell(b_max, b) >= n[b]) continue;
      const int a0 = std::max(0, cell(a_min - eps, a)), a1 = std::min(n[a] - 1, cell(a_max + eps, a));
      const int b0 = std::max(0, cell(b_min - eps, b)), b1 = std::min(n[b] - 1, cell(b_max + eps, b));
      bool full = true;
      for (int vb = b0; vb <= b1 && full; ++vb) {
        const std::uint8_t* row = labels + i * stride[k] + vb * stride[b];
        for (int va = a0; va <= a1; ++va) {
          if (row[va * stride[a]] != occ) {
            full = false;
            break;
          }
        }
      }
      if (full) return true;
    }
  }
  return false;
}

void visibleFrom(const OccupancyGrid& grid, const Vec3d& a, std::span<const VoxelIndex> targets, std::uint8_t* visible) {
  for (std::size_t i = 0; i < targets.size(); ++i) visible[i] = firstOccupied(grid, a, targets[i]) ? 0 : 1;
}

}  // namespace occamview
