#pragma once
// Candidate views, coarse to fine (docs/backbone.md §4): lattice stages of `free` voxels at
// floor-relative heights, each with V view directions spread over the whole sphere (Fibonacci
// lattice), kept in a pool keyed by (voxel, view index).

#include <cstdint>
#include <map>
#include <vector>

#include "occamview/core/pose.h"
#include "occamview/occupancy/occupancy_grid.h"

namespace occamview {

struct CandidateStage {
  double lattice_m = 1.0;         ///< xy spacing of the lattice (rounded to whole voxels)
  std::vector<double> heights_m;  ///< above the floor of each level
  int views = 5;                  ///< view directions per location
};

struct CandidatePoolConfig {
  /// docs/backbone.md §4 for our ≈2.5 m homes: stage 0 every 1.0 m at 1.5 m with 5 views, stage 1
  /// every 0.5 m at 1.0 m and 1.9 m with 15 views.
  std::vector<CandidateStage> stages = {{1.0, {1.5}, 5}, {0.5, {1.0, 1.9}, 15}};
  /// Floors of the scene's levels (world z). Heights are measured from each; the episode fills this
  /// from the scene's rooms (the bounds' z-min when it has none).
  std::vector<double> floor_levels_z_m = {0.0};
  /// A candidate is dropped when its IG is below this share of the pixels of the IG render.
  double prune_fraction = 0.005;
  void validate() const;
};

struct PoolCandidate {
  std::uint64_t key = 0;  ///< linear voxel index · kMaxViews + view; the tie-break order
  VoxelIndex voxel;
  int view = 0;
  int stage = 0;
  Pose T_W_C = Pose::Identity();
  double ig = 0;  ///< uncovered pixels at the last scoring
};

/// Unit view directions i = 0..n−1 of the Fibonacci sphere: z = 1 − (2i + 1)/n, azimuth i·golden
/// angle. Evenly spread over the whole sphere; never exactly vertical.
std::vector<Vec3d> fibonacciDirections(int n);

class CandidatePool {
 public:
  static constexpr std::uint64_t kMaxViews = 64;

  explicit CandidatePool(CandidatePoolConfig config = {});

  /// Adds the current stage's lattice voxels that are `free` now and were never sampled before.
  /// Returns how many candidates were added.
  std::size_t update(const OccupancyGrid& grid);
  /// Moves to the next stage (and samples its lattice on the next update). False at the last.
  bool advanceStage();
  int stage() const { return stage_; }
  bool lastStage() const { return stage_ + 1 >= static_cast<int>(config_.stages.size()); }

  /// The pool in key order.
  const std::map<std::uint64_t, PoolCandidate>& candidates() const { return pool_; }
  std::map<std::uint64_t, PoolCandidate>& candidates() { return pool_; }
  std::size_t size() const { return pool_.size(); }
  bool empty() const { return pool_.empty(); }
  void erase(std::uint64_t key) { pool_.erase(key); }
  /// Drops candidates with ig < prune_fraction · pixels; returns how many.
  std::size_t prune(int ig_pixels);
  const CandidatePoolConfig& config() const { return config_; }

 private:
  CandidatePoolConfig config_;
  int stage_ = 0;
  std::vector<std::vector<Vec3d>> directions_;  // per stage
  std::vector<std::uint8_t> sampled_;           // per voxel: 1 + stage it was sampled for
  std::map<std::uint64_t, PoolCandidate> pool_;
};

}  // namespace occamview
