#pragma once
// Template body of traverseSegment (Amanatides & Woo, "A Fast Voxel Traversal Algorithm", 1987).

#include <algorithm>
#include <cmath>
#include <limits>

namespace occamview {

// Start of the walk a→b: the segment clipped to the grid box (slabs) and, per axis, the first
// voxel, the step direction, the parameter of the next boundary and the parameter per voxel.
// Shared by traverseSegment and firstOccupied so both walk with the same arithmetic.
struct SegmentWalkStart {
  double t0 = 0, t1 = 1;
  int idx[3], step[3];
  double t_max[3], t_delta[3];
};

// The grid box's maximum corner, origin + dims·s, one fused multiply-add per axis.
inline Vec3d gridUpperCorner(const OccupancyGrid& grid) {
  const double s = grid.voxelSize();
  const Vec3d lo = grid.origin_W();
  const Vec3i n = grid.dims();
  return {std::fma(n.x(), s, lo.x()), std::fma(n.y(), s, lo.y()), std::fma(n.z(), s, lo.z())};
}

/// False when the segment misses the grid.
inline bool startSegmentWalk(const OccupancyGrid& grid, const Vec3d& a, const Vec3d& b, SegmentWalkStart& w) {
  const double s = grid.voxelSize();
  const Vec3d lo = grid.origin_W();
  // Every product that meets a sum is one explicit fused multiply-add, so the arithmetic is the
  // same in every translation unit.
  const Vec3d hi = gridUpperCorner(grid);
  const Vec3d d = b - a;
  // Clip the segment to the grid box (slabs).
  double t0 = 0.0, t1 = 1.0;
  for (int k = 0; k < 3; ++k) {
    if (std::abs(d[k]) < 1e-300) {
      if (a[k] < lo[k] || a[k] >= hi[k]) return false;
      continue;
    }
    double ta = (lo[k] - a[k]) / d[k], tb = (hi[k] - a[k]) / d[k];
    if (ta > tb) std::swap(ta, tb);
    t0 = std::max(t0, ta);
    t1 = std::min(t1, tb);
  }
  if (t0 > t1) return false;
  const Vec3d p0(std::fma(t0, d.x(), a.x()), std::fma(t0, d.y(), a.y()), std::fma(t0, d.z(), a.z()));
  int* idx = w.idx;
  int* step = w.step;
  double* t_max = w.t_max;
  double* t_delta = w.t_delta;
  const Vec3i dims = grid.dims();
  for (int k = 0; k < 3; ++k) {
    const double q = (p0[k] - lo[k]) / s;
    idx[k] = std::clamp(static_cast<int>(std::floor(q)), 0, dims[k] - 1);
    if (d[k] > 0) {
      step[k] = 1;
      t_delta[k] = s / d[k];
      t_max[k] = (std::fma(idx[k] + 1, s, lo[k]) - a[k]) / d[k];
    } else if (d[k] < 0) {
      step[k] = -1;
      t_delta[k] = -s / d[k];
      t_max[k] = (std::fma(idx[k], s, lo[k]) - a[k]) / d[k];
    } else {
      step[k] = 0;
      t_delta[k] = std::numeric_limits<double>::infinity();
      t_max[k] = std::numeric_limits<double>::infinity();
    }
  }
  w.t0 = t0;
  w.t1 = t1;
  return true;
}

template <typename Visit>
void traverseSegment(const OccupancyGrid& grid, const Vec3d& a, const Vec3d& b, Visit&& visit) {
  SegmentWalkStart w;
  if (!startSegmentWalk(grid, a, b, w)) return;
  const Vec3i dims = grid.dims();
  int* idx = w.idx;
  const int* step = w.step;
  double* t_max = w.t_max;
  const double* t_delta = w.t_delta;
  const double t1 = w.t1;
  double t = w.t0;
  while (true) {
    if (!visit(VoxelIndex{idx[0], idx[1], idx[2]}, t)) return;
    const double tm = std::min({t_max[0], t_max[1], t_max[2]});
    if (tm > t1) return;
    // Step every axis whose boundary is crossed at tm (edges and corners at once).
    const double tie = 1e-12 * std::max(1.0, std::abs(tm));
    for (int k = 0; k < 3; ++k) {
      if (t_max[k] <= tm + tie) {
        idx[k] += step[k];
        t_max[k] += t_delta[k];
        if (idx[k] < 0 || idx[k] >= dims[k]) return;
      }
    }
    t = tm;
  }
}

}  // namespace occamview
