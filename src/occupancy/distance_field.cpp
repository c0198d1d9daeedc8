#include "occamview/occupancy/distance_field.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace occamview {

namespace {
constexpr float kInf = 1e20f;

// 1D squared distance transform of f (lower envelope of parabolas), in place over a strided line.
void dt1d(float* f, int n, std::size_t stride, std::vector<float>& d, std::vector<int>& v, std::vector<float>& z,
          std::vector<float>& line) {
  line.resize(n);
  for (int i = 0; i < n; ++i) line[i] = f[i * stride];
  d.resize(n);
  v.resize(n);
  z.resize(n + 1);
  int k = 0;
  v[0] = 0;
  z[0] = -kInf;
  z[1] = kInf;
  for (int q = 1; q < n; ++q) {
    if (line[q] >= kInf) continue;  // no parabola for an infinite sample
    if (line[v[k]] >= kInf) {
      v[k] = q;
      continue;
    }
    float s;
    while (true) {
      const int p = v[k];
      s = ((line[q] + static_cast<float>(q) * q) - (line[p] + static_cast<float>(p) * p)) / (2.f * (q - p));
      if (s <= z[k] && k > 0) {
        --k;
        continue;
      }
      break;
    }
    ++k;
    v[k] = q;
    z[k] = s;
    z[k + 1] = kInf;
  }
  if (line[v[0]] >= kInf && k == 0) {
    for (int i = 0; i < n; ++i) f[i * stride] = kInf;
    return;
  }
  k = 0;
  for (int q = 0; q < n; ++q) {
    while (z[k + 1] < static_cast<float>(q)) ++k;
    const float dq = static_cast<float>(q - v[k]);
    d[q] = dq * dq + line[v[k]];
  }
  for (int i = 0; i < n; ++i) f[i * stride] = std::min(d[i], kInf);
}
}  // namespace

std::vector<float> squaredDistanceTransform(const std::vector<std::uint8_t>& obstacle, const Vec3i& dims) {
  const int nx = dims.x(), ny = dims.y(), nz = dims.z();
  std::vector<float> f(obstacle.size());
  for (std::size_t i = 0; i < f.size(); ++i) f[i] = obstacle[i] ? 0.f : kInf;
  const std::size_t sx = 1, sy = static_cast<std::size_t>(nx), sz = static_cast<std::size_t>(nx) * ny;
#pragma omp parallel
  {
    std::vector<float> d, z, line;
    std::vector<int> v;
#pragma omp for
    for (int k = 0; k < nz; ++k) {
      for (int j = 0; j < ny; ++j) dt1d(&f[k * sz + j * sy], nx, sx, d, v, z, line);
    }
#pragma omp for
    for (int k = 0; k < nz; ++k) {
      for (int i = 0; i < nx; ++i) dt1d(&f[k * sz + i], ny, sy, d, v, z, line);
    }
#pragma omp for
    for (int j = 0; j < ny; ++j) {
      for (int i = 0; i < nx; ++i) dt1d(&f[j * sy + i], nz, sz, d, v, z, line);
    }
  }
  return f;
}

ClearanceField::ClearanceField(const OccupancyGrid& grid) : grid_(&grid) {
  std::vector<std::uint8_t> obstacle(grid.numVoxels());
  for (std::size_t i = 0; i < obstacle.size(); ++i) {
    const VoxelState s = grid.stateLinear(i);
    obstacle[i] = s == VoxelState::kOccupied || s == VoxelState::kUnknown;
  }
  const std::vector<float> sq = squaredDistanceTransform(obstacle, grid.dims());
  dist_m_.resize(sq.size());
  const Vec3i dims = grid.dims();
  const double s = grid.voxelSize();
  for (std::size_t i = 0; i < sq.size(); ++i) {
    const VoxelIndex v = grid.fromLinear(i);
    // The outside of the grid is unknown: the nearest outside voxel centre is index −1 or dims.
    const int border = std::min({v.x + 1, v.y + 1, v.z + 1, dims.x() - v.x, dims.y() - v.y, dims.z() - v.z});
    dist_m_[i] = static_cast<float>(std::min(std::sqrt(static_cast<double>(sq[i])), static_cast<double>(border)) * s);
  }
}

}  // namespace occamview
