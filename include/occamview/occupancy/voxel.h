#pragma once
// Voxel states and indices of the occupancy grid.

#include <cstdint>
#include <functional>

namespace occamview {

/// The four labels of the ActiveGAMER grid (docs/backbone.md §3). A label other than kUnknown is never
/// revised once set.
enum class VoxelState : std::uint8_t {
  kUnknown = 0,
  kFree = 1,             ///< observed empty, farther than surface_dist from every occupied voxel
  kFreeNearSurface = 2,  ///< observed empty, within surface_dist of an occupied voxel
  kOccupied = 3,         ///< observed surface
};

/// The three-state view OccamView reads: OCC = occupied; FREE = free or free-near-surface;
/// UNK = unknown.
enum class TriState : std::uint8_t { kUnk = 0, kFree = 1, kOcc = 2 };

constexpr TriState toTriState(VoxelState s) {
  return s == VoxelState::kOccupied ? TriState::kOcc : s == VoxelState::kUnknown ? TriState::kUnk : TriState::kFree;
}

/// Integer voxel coordinates. Voxel (x, y, z) spans [origin + i·s, origin + (i+1)·s) per axis and
/// its reference point is its centre origin + (i + ½)·s (docs/occupancy.md).
struct VoxelIndex {
  int x = 0, y = 0, z = 0;
  friend bool operator==(const VoxelIndex&, const VoxelIndex&) = default;
  friend auto operator<=>(const VoxelIndex&, const VoxelIndex&) = default;
};

}  // namespace occamview

template <>
struct std::hash<occamview::VoxelIndex> {
  std::size_t operator()(const occamview::VoxelIndex& v) const noexcept {
    return (static_cast<std::size_t>(v.x) * 73856093u) ^ (static_cast<std::size_t>(v.y) * 19349663u) ^
           (static_cast<std::size_t>(v.z) * 83492791u);
  }
};
