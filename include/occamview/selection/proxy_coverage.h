#pragma once
// The occlusion-aware proxy coverage AC(c) of eq. 9: how many unknown proxy voxels around the
// confident objects a candidate view would see, each weighted by its object's confidence w_j.
// Three ways to the same numbers: the exact walk (what the selector uses), a ray-free upper bound
// (where pruning starts), and a brute-force reference for the tests.

#include <span>
#include <vector>

#include "occamview/core/camera.h"
#include "occamview/occupancy/occupancy_grid.h"
#include "occamview/selection/occamview_config.h"
#include "occamview/selection/view_selector.h"

namespace occamview {

/// AC(c) of eq. 9 for every candidate. Visibility and the outward test depend only on the camera
/// centre and are computed once per distinct position; parallel over positions, deterministic.
/// AC = Σ_j w_j · (count of U_j's voxels passing the three indicators), summed in object order.
std::vector<double> proxyCoverage(const std::vector<ObjectProxy>& proxies, const OccupancyGrid& grid, const PinholeCamera& camera,
                                  std::span<const Candidate> candidates, const OccamViewConfig& config, int num_threads = 0);
/// An upper bound of AC for every candidate, without rays: AC with vis ≡ 1 and a frustum grown by
/// a small margin (float, vectorised), less the proxies no voxel of which is visible from the
/// candidate's centre by hiddenBehindOccupiedLayer (ray_query.h; a wall between rooms). What
/// select's pruning starts from. (The exact walks skip those proxies too.)
std::vector<double> proxyCoverageBound(const std::vector<ObjectProxy>& proxies, const OccupancyGrid& grid,
                                       const PinholeCamera& camera, std::span<const Candidate> candidates,
                                       const OccamViewConfig& config, int num_threads = 0);
/// The same by brute force, candidate by candidate and voxel by voxel (the test reference).
std::vector<double> proxyCoverageReference(const std::vector<ObjectProxy>& proxies, const OccupancyGrid& grid,
                                           const PinholeCamera& camera, std::span<const Candidate> candidates,
                                           const OccamViewConfig& config);

}  // namespace occamview
