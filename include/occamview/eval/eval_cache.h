#pragma once
// The cache of the evaluator's per-scene preparation (docs/performance.md §The evaluation cache):
// the GT samples, the reachable GT free space, the observable-GT mask and the held-out view poses
// depend only on the scene's geometry and a few eval settings, yet cost seconds a scene. Entries
// are content-addressed (SHA-256 of what the preparation reads plus a format version), written
// through a temporary name and an atomic rename (concurrent writers each rename a complete copy),
// verified on read (a corrupt, truncated or foreign entry is recomputed, never trusted) and bounded
// in total size (the least recently used entries are removed first).

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "occamview/core/pose.h"
#include "occamview/eval/evaluator.h"

namespace occamview {

struct Scene;

/// Where the cache lives and whether it is used; not part of an episode's configuration (results
/// never depend on it). The CLI's --cache-dir / --no-cache and Python's cache_dir= / cache= set it.
struct CacheOptions {
  bool enabled = true;
  std::string dir;  ///< empty: defaultCacheDir()
  /// Total size bound of the evaluation entries; 0: OCCAMVIEW_CACHE_MAX_MB from the environment,
  /// else kDefaultCacheMaxBytes.
  std::uint64_t max_bytes = 0;
};

/// 2 GiB: a few hundred scenes' entries at the default GT density (5–20 MB each).
constexpr std::uint64_t kDefaultCacheMaxBytes = 2ull << 30;

/// $XDG_CACHE_HOME/occamview, else $HOME/.cache/occamview; empty when neither variable is set.
std::string defaultCacheDir();

/// The evaluator's preparation, as cached.
struct EvalPreparation {
  SurfaceSamples gt;
  ReachableSpace space;
  std::vector<std::uint8_t> observable;
  std::vector<Pose> view_poses;  ///< held-out views; their frames are rendered again on use
};

/// What the preparation reads, as text: the format version, the SHA-256 of the mesh's positions,
/// triangles and face instances, the scene bounds and start position, and the eval settings it
/// uses (gt_points, gt_density_per_m2, gt_seed, observable_*, viewpoint_*, render_views,
/// render_seed). Two preparations with one descriptor are identical bit for bit.
std::string evalPreparationDescriptor(const Scene& scene, const EvalConfig& config);

class EvalCache {
 public:
  /// A cache in `dir` (created on first store). `max_bytes` 0: CacheOptions' rule.
  explicit EvalCache(std::string dir, std::uint64_t max_bytes = 0);
  /// The cache `options` asks for, or nullopt when disabled or no directory can be named.
  static std::optional<EvalCache> open(const CacheOptions& options);

  const std::string& dir() const { return dir_; }
  std::uint64_t maxBytes() const { return max_bytes_; }
  /// The entry's file for a descriptor (eval-<sha256>.bin).
  std::string entryPath(const std::string& descriptor) const;

  /// The entry for `descriptor`, or nullopt (kMiss: none; kRejected: present but corrupt,
  /// truncated or written for another descriptor). A hit refreshes the entry's time for eviction.
  std::optional<EvalPreparation> load(const std::string& descriptor, CacheOutcome* outcome = nullptr) const;
  /// Writes the entry (temporary name, atomic rename), then evicts the least recently used
  /// entries beyond maxBytes(). Returns false, with the reason in *why, when the directory cannot
  /// be written: a cache that cannot store only costs time.
  bool store(const std::string& descriptor, const EvalPreparation& prep, std::string* why = nullptr) const;
  /// Removes least recently used entries until the cache holds at most maxBytes() (the newest
  /// entry always stays). Returns how many were removed.
  int evict() const;

 private:
  std::string dir_;
  std::uint64_t max_bytes_;
};

/// The preparation computed from scratch (what Evaluator does without a cache).
EvalPreparation prepareEvaluation(const Scene& scene, const Raycaster& rays, const EvalConfig& config);

/// Binary form of an entry and its reader (exposed for the tests and the fuzz target): the reader
/// throws FormatError for anything but a complete entry of `descriptor`.
std::string encodeEvalPreparation(const std::string& descriptor, const EvalPreparation& prep);
EvalPreparation decodeEvalPreparation(const std::string& bytes, const std::string& descriptor);

}  // namespace occamview
