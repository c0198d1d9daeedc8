#pragma once
// Dense occupancy grid over the scene bounds (docs/backbone.md §3).

#include <array>
#include <cmath>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "occamview/core/aabb.h"
#include "occamview/core/image.h"
#include "occamview/occupancy/voxel.h"

namespace occamview {

/// Which layer just in front of observed surfaces becomes (docs/backbone.md §3 "The shell").
enum class ShellRule : std::uint8_t {
  kActiveGamer,  ///< 0.05 m ≤ d − z ≤ surface_dist matches no rule and stays unknown for ever
  kResolve,      ///< that layer becomes free-near-surface (observed, not a candidate position)
};

/// How a depth frame updates the grid.
enum class IntegratorType : std::uint8_t {
  kProjective,  ///< ActiveGAMER's rule: project every unknown voxel of the frustum into the image
  kRaycast,     ///< 3D DDA (Amanatides & Woo) along each pixel's ray; same labels, same thresholds
};

struct OccupancyGridConfig {
  double voxel_size_m = 0.05;
  double margin_m = 0.0;  ///< the grid covers the bounds grown by this on every side
  /// Free candidates need d − z > surface_dist; a free voxel within surface_dist of an occupied
  /// voxel is free-near-surface. 0.5 m for rooms, 0.3 m for large homes (docs/backbone.md §3).
  double surface_dist_m = 0.5;
  double occupied_band_m = 0.05;  ///< |d − z| < this → occupied
  ShellRule shell = ShellRule::kActiveGamer;
  IntegratorType integrator = IntegratorType::kProjective;
  int num_threads = 0;  ///< OpenMP threads for integrate(); 0 = default
  /// Throws ConfigError naming the field.
  void validate() const;
};

/// Counts of each label.
struct VoxelCounts {
  std::size_t unknown = 0, free = 0, free_near_surface = 0, occupied = 0;
};

class OccupancyGrid {
 public:
  /// Grid over `bounds_W` (grown by config.margin_m), origin at the minimum corner; each axis has
  /// ceil(size / voxel) voxels. Every voxel starts unknown.
  OccupancyGrid(const Aabb& bounds_W, OccupancyGridConfig config = {});
  /// Grid with an explicit origin (minimum corner) and size in voxels; margin_m is not applied.
  OccupancyGrid(const Vec3d& origin_W, const Vec3i& dims, OccupancyGridConfig config);
  OccupancyGrid(const OccupancyGrid&) = delete;  // large: copy explicitly
  OccupancyGrid& operator=(const OccupancyGrid&) = delete;
  OccupancyGrid(OccupancyGrid&&) noexcept = default;
  OccupancyGrid& operator=(OccupancyGrid&&) noexcept = default;
  void copyFrom(const OccupancyGrid& other);

  const OccupancyGridConfig& config() const { return config_; }
  Vec3i dims() const { return dims_; }
  std::size_t numVoxels() const { return states_.size(); }
  const Vec3d& origin_W() const { return origin_W_; }
  double voxelSize() const { return config_.voxel_size_m; }

  bool inBounds(const VoxelIndex& v) const {
    return v.x >= 0 && v.y >= 0 && v.z >= 0 && v.x < dims_.x() && v.y < dims_.y() && v.z < dims_.z();
  }
  std::size_t linear(const VoxelIndex& v) const { return (static_cast<std::size_t>(v.z) * dims_.y() + v.y) * dims_.x() + v.x; }
  VoxelIndex fromLinear(std::size_t i) const;
  /// The voxel containing p (floor((p − origin) / s)); may be out of bounds.
  VoxelIndex voxelAt(const Vec3d& p_W) const;
  VoxelIndex voxelAt(const Vec3f& p_W) const { return voxelAt(Vec3d(p_W.cast<double>())); }
  /// Centre of a voxel: origin + (index + ½)·s, per axis one fused multiply-add (inline: the
  /// proxy extraction computes it for every unknown voxel around an object).
  Vec3d center(const VoxelIndex& v) const {
    const double s = config_.voxel_size_m;
    return {std::fma(v.x + 0.5, s, origin_W_.x()), std::fma(v.y + 0.5, s, origin_W_.y()), std::fma(v.z + 0.5, s, origin_W_.z())};
  }
  /// Minimum corner of a voxel: origin + index·s.
  Vec3d corner(const VoxelIndex& v) const;

  /// State of a voxel; out-of-bounds voxels read as unknown.
  VoxelState state(const VoxelIndex& v) const {
    return inBounds(v) ? static_cast<VoxelState>(states_[linear(v)]) : VoxelState::kUnknown;
  }
  TriState tri(const VoxelIndex& v) const { return toTriState(state(v)); }
  VoxelState stateLinear(std::size_t i) const { return static_cast<VoxelState>(states_[i]); }
  /// Sets a label. Labels are never revised by the integrators; this is for tests and loading.
  void set(const VoxelIndex& v, VoxelState s);
  const std::vector<std::uint8_t>& raw() const { return states_; }
  VoxelCounts counts() const;
  /// A stamp of the contents (geometry and labels): it stays the same while the grid is not
  /// changed and is new after any change (set, markOccupied, copyFrom, construction, load). Two
  /// grids share a stamp only when one is a copyFrom of the other and neither changed since. A
  /// cache keyed by it needs no hash of the labels. Mutations only clear it; the next call draws a
  /// fresh one from a process-wide counter, so it costs nothing in the integrators' loops. Not to be
  /// called concurrently with a change of the grid (nothing in the grid is).
  std::uint64_t revision() const;

  /// Squared distance, in voxel units, from a voxel centre to the nearest occupied voxel centre,
  /// maintained by the integrators; saturates at cap = floor((surface_dist/voxel)²) + 1, which
  /// means "farther than surface_dist".
  std::uint16_t occupiedDistSq(std::size_t linear_index) const { return occ_dist_sq_[linear_index]; }
  std::uint16_t occupiedDistSqCap() const { return dist_cap_sq_; }

  /// Marks voxels occupied and updates the distance-to-occupied field (site propagation).
  /// Used by the integrators; voxels already labelled are left as they are.
  void markOccupied(const std::vector<std::size_t>& linear_indices);
  /// True when the voxel centre is within surface_dist of an occupied voxel centre.
  bool nearOccupied(std::size_t linear_index) const;

  /// Binary save (zlib-compressed labels) and load; atomic write; errors name the file and field.
  void save(const std::string& path) const;
  static OccupancyGrid load(const std::string& path);

  /// Horizontal slice at height z_m (one pixel per voxel, +y up the image): unknown grey, free
  /// light green, free-near-surface light blue, occupied dark red. Out-of-range z is an error.
  ImageRgb8 sliceImage(double z_m, int pixels_per_voxel = 4) const;
  /// Top-down summary: per column, occupied if any voxel is, else free if any is, else unknown.
  ImageRgb8 topDownImage(int pixels_per_voxel = 4) const;

 private:
  void init(const Vec3d& origin_W, const Vec3i& dims);

  OccupancyGridConfig config_;
  Vec3i dims_ = Vec3i::Zero();
  Vec3d origin_W_ = Vec3d::Zero();
  std::vector<std::uint8_t> states_;
  std::vector<std::uint16_t> occ_dist_sq_;
  std::vector<std::array<std::int16_t, 3>> occ_site_;  // nearest occupied voxel, or −1s
  std::uint16_t dist_cap_sq_ = 0;
  int surface_r_sq_vox_ = 0;
  // 0: changed since the last revision() call. A moved-from grid is empty and gets a new stamp.
  struct Stamp {
    mutable std::uint64_t value = 0;
    Stamp() = default;
    Stamp(Stamp&& o) noexcept : value(o.value) { o.value = 0; }
    Stamp& operator=(Stamp&& o) noexcept {
      value = o.value;
      o.value = 0;
      return *this;
    }
  } revision_;
};

}  // namespace occamview
