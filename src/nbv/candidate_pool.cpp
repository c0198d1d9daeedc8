#include "occamview/nbv/candidate_pool.h"

#include <cmath>
#include <numbers>
#include <string>

#include "occamview/core/error.h"

namespace occamview {

void CandidatePoolConfig::validate() const {
  if (stages.empty() || stages.size() > 8) throw ConfigError("candidates.stages: 1 to 8 stages are required");
  int total_views = 0;
  for (std::size_t s = 0; s < stages.size(); ++s) {
    const auto& st = stages[s];
    const std::string at = "candidates.stages[" + std::to_string(s) + "]";
    if (!(st.lattice_m > 0)) throw ConfigError(at + ".lattice_m: " + std::to_string(st.lattice_m) + " is not > 0");
    if (st.views < 1) throw ConfigError(at + ".views: " + std::to_string(st.views) + " is not >= 1");
    if (st.heights_m.empty()) throw ConfigError(at + ".heights_m: at least one height is required");
    total_views += st.views;
  }
  if (total_views > static_cast<int>(CandidatePool::kMaxViews)) {
    throw ConfigError("candidates.stages: " + std::to_string(total_views) + " views in all, at most " +
                      std::to_string(CandidatePool::kMaxViews));
  }
  if (floor_levels_z_m.empty()) throw ConfigError("candidates.floor_levels_z_m: at least one level is required");
  if (!(prune_fraction >= 0 && prune_fraction < 1)) {
    throw ConfigError("candidates.prune_fraction: " + std::to_string(prune_fraction) + " is not in [0, 1)");
  }
}

std::vector<Vec3d> fibonacciDirections(int n) {
  std::vector<Vec3d> d;
  const double golden = std::numbers::pi * (3.0 - std::sqrt(5.0));
  for (int i = 0; i < n; ++i) {
    const double z = 1.0 - (2.0 * i + 1.0) / n;
    const double r = std::sqrt(std::max(0.0, 1.0 - z * z));
    const double phi = golden * i;
    d.emplace_back(r * std::cos(phi), r * std::sin(phi), z);
  }
  return d;
}

CandidatePool::CandidatePool(CandidatePoolConfig config) : config_(std::move(config)) {
  config_.validate();
  for (const auto& st : config_.stages) directions_.push_back(fibonacciDirections(st.views));
}

bool CandidatePool::advanceStage() {
  if (lastStage()) return false;
  ++stage_;
  return true;
}

std::size_t CandidatePool::update(const OccupancyGrid& grid) {
  if (sampled_.size() != grid.numVoxels()) sampled_.assign(grid.numVoxels(), 0);
  const CandidateStage& st = config_.stages[static_cast<std::size_t>(stage_)];
  const int step = std::max(1, static_cast<int>(std::lround(st.lattice_m / grid.voxelSize())));
  int view_offset = 0;
  for (int s = 0; s < stage_; ++s) view_offset += config_.stages[static_cast<std::size_t>(s)].views;
  const std::uint8_t bit = static_cast<std::uint8_t>(1u << stage_);
  const Vec3i dims = grid.dims();
  std::size_t added = 0;
  // Layers in level order, then height order; the pool map keeps key order regardless.
  for (double floor_z : config_.floor_levels_z_m) {
    for (double h : st.heights_m) {
      const int z = grid.voxelAt(Vec3d(grid.origin_W().x(), grid.origin_W().y(), floor_z + h)).z;
      if (z < 0 || z >= dims.z()) continue;
      for (int y = 0; y < dims.y(); y += step) {
        for (int x = 0; x < dims.x(); x += step) {
          const VoxelIndex v{x, y, z};
          const std::size_t li = grid.linear(v);
          if ((sampled_[li] & bit) || grid.stateLinear(li) != VoxelState::kFree) continue;
          sampled_[li] |= bit;
          const Vec3d c = grid.center(v);
          const auto& dirs = directions_[static_cast<std::size_t>(stage_)];
          for (int k = 0; k < static_cast<int>(dirs.size()); ++k) {
            PoolCandidate pc;
            pc.view = view_offset + k;
            pc.key = static_cast<std::uint64_t>(li) * kMaxViews + static_cast<std::uint64_t>(pc.view);
            pc.voxel = v;
            pc.stage = stage_;
            pc.T_W_C = lookAt(c.cast<float>(), dirs[static_cast<std::size_t>(k)].cast<float>());
            pool_.emplace(pc.key, pc);
            ++added;
          }
        }
      }
    }
  }
  return added;
}

std::size_t CandidatePool::prune(int ig_pixels) {
  const double min_ig = config_.prune_fraction * ig_pixels;
  std::size_t n = 0;
  for (auto it = pool_.begin(); it != pool_.end();) {
    if (it->second.ig < min_ig) {
      it = pool_.erase(it);
      ++n;
    } else {
      ++it;
    }
  }
  return n;
}

}  // namespace occamview
