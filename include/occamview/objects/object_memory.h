#pragma once
// The online object memory (paper eq. 4–5) and the hidden-region proxies (eq. 6–8).

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "occamview/core/frame.h"
#include "occamview/objects/detector.h"
#include "occamview/occupancy/occupancy_grid.h"

namespace occamview {

struct ObjectMemoryConfig {
  /// A detection needs this many valid depth pixels in its box (else it is dropped).
  int min_valid_pixels = 20;
  /// The object's points (eq. 4's P_b restricted to the object): a detector centres its box on the
  /// object, so the median depth d_c of the box's central part (the middle `center_fraction` of
  /// its width and height) is the object's; an object is about as deep as it is wide, so the points
  /// kept are those with |depth − d_c| ≤ Δ, Δ = half the box's larger metric side at d_c, clamped
  /// to [depth_band_min_m, depth_band_max_m]. The wall behind a chair falls outside the band.
  double center_fraction = 1.0 / 3.0;
  double depth_band_min_m = 0.15;
  double depth_band_max_m = 1.0;
  /// δ_merge: same label and centroids closer than this merge. 0.5 m: farther than the centroid
  /// jitter of one object seen from different sides (≈ its half size), closer than two chairs.
  double merge_distance_m = 0.5;
  /// Association: `label` (the paper: same label within δ_merge) | `any` (the nearest object within
  /// δ_merge whatever its label, by 3D place alone: a label that flickers between views, or two
  /// detectors naming one chair differently, do not split an object; the object keeps the label of
  /// its best-scoring detection).
  std::string associate = "label";
  /// Confirmation across views (0 or 1: off, every detection is taken at once). N ≥ 2: a detection
  /// with confirm_floor ≤ score < η_det is kept as a tentative object; it becomes an object only when
  /// detections in N different views (update calls) agree on its place (associate's rule), with the
  /// weight 1 − Π_v (1 − s_v) over the best score s_v of each view (independent evidence: two views
  /// at 0.3 give 0.51). A detection with score ≥ η_det is an object at once, as without confirmation.
  /// The episode gives the detector confirm_floor as its threshold.
  int confirm_views = 0;
  double confirm_floor = 0.05;
  /// η_det: the episode sets it from detector.score_threshold (not a setting of its own).
  double detection_threshold = 0.25;
  bool confirms() const { return confirm_views >= 2; }
};

struct ObjectEntry {
  Vec3d centroid_W = Vec3d::Zero();  ///< x_j: per-axis median of the object's cluster (merged: point-weighted)
  Vec3d extent_min_W = Vec3d::Zero(), extent_max_W = Vec3d::Zero();  ///< 10th–90th percentile box (merged: union)
  std::string label;                                                 ///< ℓ_j
  double weight = 0;                                                 ///< w_j = the maximum score seen
  std::size_t points = 0;                                            ///< cluster points merged so far
  int observations = 0;
  std::vector<std::int32_t> instances;  ///< scene instances behind its detections (oracle), sorted, unique
  Vec3d extent() const { return extent_max_W - extent_min_W; }  ///< r_j
};

/// What one detection became (for tests and logs).
struct DetectionPoints {
  std::vector<Vec3d> cluster_W;  ///< the object's cluster, world frame
  std::size_t valid = 0;         ///< valid depth pixels in the box
};

class ObjectMemory {
 public:
  explicit ObjectMemory(ObjectMemoryConfig config = {});
  /// Back-projects each detection's valid in-box depth pixels with the frame's pose (eq. 4), keeps
  /// the object's depth cluster, takes its robust centroid (eq. 5) and extent, and merges.
  /// Returns how many detections were used.
  int update(const std::vector<Detection>& detections, const Frame& frame);
  /// The object cluster of one detection (empty when it has too few valid pixels).
  DetectionPoints clusterOf(const Detection& d, const Frame& frame) const;
  const std::vector<ObjectEntry>& objects() const { return objects_; }
  /// Tentative objects (confirmation on): seen in fewer than confirm_views views so far; their
  /// weight is the confirmed weight they would have now. Never read by the selector.
  const std::vector<ObjectEntry>& tentative() const { return tentative_; }
  bool empty() const { return objects_.empty(); }
  /// Replaces the entries (for the ablation memories built from ground truth or random centres).
  void setObjects(std::vector<ObjectEntry> objects) { objects_ = std::move(objects); }
  const ObjectMemoryConfig& config() const { return config_; }

 private:
  /// clusterOf's rule, handing each kept point (world frame, float as computed) to `keep` in
  /// row-major order; returns the box's valid pixel count, or 0 with nothing kept when too few.
  template <typename Keep>
  std::size_t cluster(const Detection& d, const Frame& frame, Keep&& keep) const;

  /// The index of the entry of `entries` a detection's entry `e` associates with, or −1.
  std::ptrdiff_t associated(const std::vector<ObjectEntry>& entries, const ObjectEntry& e) const;
  /// update()'s rule with confirmation on, for one lifted detection.
  void confirmOrHold(ObjectEntry e);

  ObjectMemoryConfig config_;
  std::vector<ObjectEntry> objects_;
  std::vector<ObjectEntry> tentative_;
  /// Per tentative entry: the views it was detected in (ascending) and the best score in each.
  std::vector<std::vector<std::pair<int, double>>> tentative_views_;
  int view_ = -1;  ///< update calls so far − 1: the current view
};

/// The q-quantiles of v for ascending qs in [0, 1], each interpolated linearly between the order
/// statistics around q·(n − 1) (numpy's default); v is non-empty and finite, and may be reordered.
std::array<double, 3> percentiles3(std::vector<double>& v, const std::array<double, 3>& qs);
std::array<double, 3> percentiles3(std::vector<float>& v, const std::array<double, 3>& qs);

struct ProxyConfig {
  /// h_j = clamp(r_j / 2 + padding, h_min, h_max) per axis. padding 0.3 m reaches past the back of
  /// an object seen from one side (its observed extent is its front); h_min 0.2 m keeps a thin or
  /// far object (few pixels) from a degenerate neighbourhood; h_max 1.5 m keeps a bed or a wall
  /// unit from claiming half a room.
  double padding_m = 0.3;
  double h_min_m = 0.2;
  double h_max_m = 1.5;
};

/// The UNK voxels of one object's neighbourhood (eq. 6–7) with their outward directions (eq. 8).
struct ObjectProxy {
  int object = 0;  ///< index into ObjectMemory::objects()
  double weight = 0;
  std::vector<VoxelIndex> voxels;
  std::vector<Vec3d> centers_W;
  std::vector<Vec3d> normals_W;  ///< (v − x_j)/|v − x_j|; zero for the voxel containing x_j (it earns no credit)
};

std::vector<ObjectProxy> extractProxies(const ObjectMemory& memory, const OccupancyGrid& grid, const ProxyConfig& config = {});

/// extractProxies across the planning steps of one episode, with the same result at every call.
/// Labels only leave UNK, so an object whose centroid and extent did not change keeps the voxels of
/// its last proxy that are still UNK; the count of UNK voxels in its box (a scan of the labels)
/// confirms that nothing else is (else, or for a new or changed object, it is extracted afresh).
/// This skips the centres and directions (a square root and three divisions per voxel), which are
/// most of the cost.
class ProxyExtractor {
 public:
  const std::vector<ObjectProxy>& extract(const ObjectMemory& memory, const OccupancyGrid& grid, const ProxyConfig& config);
  /// Per proxy of the last extract(): the index, among the proxies of the call before, of the one
  /// it equals (same object geometry, the same voxels in the same order, so the same centres and
  /// directions), or −1. A caller that derives data from the proxies can keep what it derived.
  const std::vector<std::int64_t>& previousIndex() const { return previous_; }

 private:
  using Key = std::array<double, 12>;  // centroid, extent, padding and h bounds
  std::vector<Key> keys_;              // of last_, per object of the last call
  std::array<double, 7> geometry_{};   // grid origin, voxel size, dims of the last call
  std::vector<ObjectProxy> last_;
  std::vector<std::int64_t> previous_;
};

}  // namespace occamview
