#pragma once
// Shared checks of the planning tests.

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "occamview/occupancy/occupancy_grid.h"

namespace occamview::test {

// Independent check of a path: points every 1 cm keep >= 5 cm from every OCC/UNK voxel box
// (scanning a 0.15 m neighbourhood by brute force), except UNK near the start.
inline void expectClear(const OccupancyGrid& g, const std::vector<Vec3d>& path) {
  const double s = g.voxelSize();
  for (std::size_t i = 1; i < path.size(); ++i) {
    const Vec3d a = path[i - 1], b = path[i];
    const int n = std::max(1, static_cast<int>(std::ceil((b - a).norm() / 0.01)));
    for (int k = 0; k <= n; ++k) {
      const Vec3d p = a + (b - a) * (static_cast<double>(k) / n);
      const VoxelIndex c = g.voxelAt(p);
      for (int dz = -3; dz <= 3; ++dz)
        for (int dy = -3; dy <= 3; ++dy)
          for (int dx = -3; dx <= 3; ++dx) {
            const VoxelIndex v{c.x + dx, c.y + dy, c.z + dz};
            const VoxelState st = g.state(v);
            if (st == VoxelState::kFree || st == VoxelState::kFreeNearSurface) continue;
            const Vec3d lo = g.corner(v), hi = lo + Vec3d::Constant(s);
            const double d = (lo - p).cwiseMax(p - hi).cwiseMax(Vec3d::Zero()).norm();
            if (st == VoxelState::kUnknown) {
              const double ds = (lo - path[0]).cwiseMax(path[0] - hi).cwiseMax(Vec3d::Zero()).norm();
              if (ds <= 0.15) continue;  // the start's exemption
            }
            ASSERT_GE(d, 0.05 - 1e-9) << "path point " << p.transpose() << " near voxel state " << static_cast<int>(st);
          }
    }
  }
}

}  // namespace occamview::test
