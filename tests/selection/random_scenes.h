#pragma once
// Random inputs the selection tests share: candidates looking at the middle of a 2 m cube, grid
// labels and object boxes. Each helper draws in a fixed order from the caller's stream, so a test
// gets the same cases every run.

#include <cmath>
#include <random>
#include <vector>

#include "occamview/objects/object_memory.h"
#include "occamview/occupancy/occupancy_grid.h"
#include "occamview/selection/view_selector.h"

namespace occamview::test {

inline Candidate looking(const Vec3f& from, const Vec3f& at, double geo = 1.0) {
  return Candidate{lookAt(from, (at - from).normalized()), geo};
}

// n candidates at random positions in [0.2, 1.8]³ looking at (1, 1, 1), their IG_geo drawn from
// `levels` values (so that ties happen).
inline std::vector<Candidate> randomCandidates(std::mt19937_64& rng, int n, int levels) {
  std::uniform_real_distribution<double> u(0, 1);
  std::vector<Candidate> c;
  for (int i = 0; i < n; ++i) {
    const Vec3f o(static_cast<float>(0.2 + 1.6 * u(rng)), static_cast<float>(0.2 + 1.6 * u(rng)),
                  static_cast<float>(0.2 + 1.6 * u(rng)));
    c.push_back(looking(o, Vec3f(1, 1, 1), std::floor(u(rng) * levels) / levels + 0.01));
  }
  return c;
}

// Every voxel in linear order: free with probability p_free, else unknown with probability
// p_unknown, else occupied.
inline void randomLabels(OccupancyGrid& grid, std::mt19937_64& rng, double p_free, double p_unknown) {
  std::uniform_real_distribution<double> u(0, 1);
  for (std::size_t i = 0; i < grid.numVoxels(); ++i)
    grid.set(grid.fromLinear(i), u(rng) < p_free      ? VoxelState::kFree
                                 : u(rng) < p_unknown ? VoxelState::kUnknown
                                                      : VoxelState::kOccupied);
}

// An object labelled "thing" with its centroid in [0.5, 1.5]³ and its box from centroid − below
// to centroid + above in each axis; the weight is the caller's to draw.
inline ObjectEntry randomBox(std::mt19937_64& rng, double below = 0.1, double above = 0.1) {
  std::uniform_real_distribution<double> u(0, 1);
  ObjectEntry o;
  o.centroid_W = Vec3d(0.5 + u(rng), 0.5 + u(rng), 0.5 + u(rng));
  o.extent_min_W = o.centroid_W - Vec3d::Constant(below);
  o.extent_max_W = o.centroid_W + Vec3d::Constant(above);
  o.label = "thing";
  return o;
}

}  // namespace occamview::test
