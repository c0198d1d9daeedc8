#pragma once
// Reconstruction evaluation (docs/episode.md §Evaluation, docs/backbone.md §7): GT points sampled
// evenly over the mesh area, the observable subset, Accuracy / Completion / Completion Ratio /
// Object Completion over all and over observable GT, rendering quality at held-out views.

#include <cstdint>
#include <limits>
#include <map>
#include <memory>
#include <mutex>
#include <random>
#include <string>
#include <vector>

#include "occamview/core/frame.h"
#include "occamview/scene/scene.h"
#include "occamview/splat/gaussian_map.h"

namespace occamview {

struct EvalConfig {
  /// GT samples per m² of mesh area for Completion and C.R. (0: gt_points samples whatever the
  /// area). 1000/m² (≈ 3 cm apart) is what 200,000 samples give on a 200 m² single room
  /// (docs/episode.md, "Evaluation"); a fixed count made a large house's metrics measure its
  /// sampling.
  double gt_density_per_m2 = 1000;
  int gt_points = 200000;  ///< GT samples when gt_density_per_m2 is 0
  /// Accuracy: surface (mean distance of each reconstruction point to the GT mesh surface, exact
  /// point–triangle distance) | samples (to the nearest GT sample, ActiveGAMER/NICE-SLAM's
  /// evaluation; it grows with the spacing of the samples). Both are always in metrics.json.
  std::string accuracy = "surface";
  std::uint64_t gt_seed = 0;             ///< fixed per scene (not the episode seed): every run scores against the same GT
  double completion_threshold_m = 0.05;  ///< Completion Ratio @5 cm
  double thin_voxel_m = 0.01;            ///< reconstruction points: Gaussian centres, one per 1 cm voxel
  // Observable GT (see observableMask).
  double observable_voxel_m = 0.10;   ///< voxels of the GT free-space flood fill
  double observable_range_m = 10.0;   ///< a viewpoint sees at most this far
  double viewpoint_spacing_m = 0.30;  ///< lattice of the dense viewpoint set (reachable voxel centres)
  int viewpoint_tests = 256;          ///< nearest lattice viewpoints tried per GT point after the normal test
  // Rendering quality.
  int render_views = 10;  ///< held-out views (0: no rendering metrics)
  std::uint64_t render_seed = 0;
  int num_threads = 0;  ///< OpenMP threads; 0 = default. Results do not depend on it.
  void validate() const;
};

/// Points sampled uniformly over the mesh area: triangle by area (seeded), then uniform barycentric.
struct SurfaceSamples {
  std::vector<Vec3f> points;
  std::vector<Vec3f> normals;          ///< unit geometric normal of the source triangle
  std::vector<std::int32_t> instance;  ///< instance id of the source triangle
};
SurfaceSamples sampleSurface(const Mesh& mesh, int n, std::uint64_t seed);

/// GT free space reachable from `start_W`: voxels of `voxel_m` over `bounds_W` connected to the
/// start's voxel through faces whose centre-to-centre segment hits no triangle.
struct ReachableSpace {
  Vec3d origin_W = Vec3d::Zero();
  Vec3i dims = Vec3i::Zero();
  double voxel_m = 0.1;
  std::vector<std::uint8_t> reachable;  ///< [z][y][x]
  std::size_t count = 0;
  Vec3d center(int x, int y, int z) const { return origin_W + Vec3d(x + 0.5, y + 0.5, z + 0.5) * voxel_m; }
  bool at(const Vec3d& p_W) const;  ///< reachable voxel containing p (false outside)
};
class Raycaster;
ReachableSpace reachableSpace(const Raycaster& rays, const Aabb& bounds_W, const Vec3d& start_W, double voxel_m,
                              int num_threads = 0);

/// n camera poses at reachable voxels whose 26 neighbours are reachable too (≥ one voxel of
/// clearance), random heading, forward z in [−0.4, 0.2], drawn from `rng`: the held-out views'
/// rule (empty when no voxel qualifies).
std::vector<Pose> randomViewPoses(const ReachableSpace& space, int n, std::mt19937_64& rng);

/// Observable GT: a point is observable when, from at least one point of the reachable GT free space
/// within `observable_range_m`, the segment to it hits nothing else. Tested first from the reachable
/// voxels on its normal line on either side (0.05, 0.15, 0.25 m away), then from the
/// `viewpoint_tests` nearest viewpoints of a lattice of reachable voxel centres
/// (`viewpoint_spacing_m`). Points behind walls, inside slabs or furniture, or facing closed voids
/// are not observable.
std::vector<std::uint8_t> observableMask(const Raycaster& rays, const ReachableSpace& space, const SurfaceSamples& gt,
                                         const EvalConfig& config);

struct PointMetrics {
  std::size_t gt_points = 0;
  double accuracy_cm = 0;           ///< eval.accuracy: to the GT surface, or to the GT samples of the subset
  double accuracy_samples_cm = 0;   ///< mean NN distance reconstruction → GT samples of the subset (the earlier definition)
  double completion_cm = 0;         ///< mean NN distance GT subset → reconstruction
  double completion_ratio_pct = 0;  ///< share of the GT subset within the threshold
};

/// Metrics of `recon` against `gt` (distances by nanoflann). Accuracy/Completion are NaN when either
/// set is empty (C.R. then 0). For tests and `occamview eval`.
PointMetrics pointMetrics(const std::vector<Vec3f>& recon, const std::vector<Vec3f>& gt, double threshold_m,
                          std::vector<float>* gt_to_recon_m = nullptr);

/// One object instance's observable GT points (its class from the scene's objects).
struct InstanceMetrics {
  std::string class_name;
  PointMetrics points;
};

struct EvalMetrics {
  std::size_t recon_points = 0, gaussians = 0;
  PointMetrics all, observable;
  PointMetrics objects_all, objects_observable;                 ///< Object Completion = completion_cm of these
  std::map<std::string, PointMetrics> objects_by_class;         ///< observable object points per class
  std::map<std::int32_t, InstanceMetrics> objects_by_instance;  ///< observable points per object instance
  /// At the held-out views; NaN (null in JSON) when there are none or the map is empty: 0 would read
  /// as a measurement (a depth L1 of 0 as perfect).
  double psnr_db = std::numeric_limits<double>::quiet_NaN(), ssim = std::numeric_limits<double>::quiet_NaN(),
         depth_l1_cm = std::numeric_limits<double>::quiet_NaN();
  int render_views = 0;
};

/// Per GT point: distance to the reconstruction (m), and covered = within the threshold.
struct CoverageLabels {
  std::vector<float> distance_m;
  std::vector<std::uint8_t> covered;
};

class Simulator;

/// evaluate() refuses maps with a Gaussian mean farther than this from the origin (100 km): its
/// distances would overflow the voxel keys and report nonsense instead of an error.
constexpr double kMaxMeanM = 1e5;

/// The number of GT samples of `mesh` under `config` (density × area, or gt_points), at least 1000.
int gtSampleCount(const Mesh& mesh, const EvalConfig& config);

class Raycaster;
class NearestGrid;  // (the evaluation's nearest-neighbour search)
class EvalCache;

/// How an evaluator's cache lookup went (eval_cache.h), for timings.json and the sweep summary.
enum class CacheOutcome { kOff, kHit, kMiss, kRejected };
const char* cacheOutcomeName(CacheOutcome o);

class Evaluator {
 public:
  /// Samples the GT, computes the observable subset from the scene's start pose and renders the
  /// held-out views with `sim` (whose scene must be `scene`). Both kept for every evaluate().
  /// With a `cache` (eval_cache.h), the preparation comes from it when it holds this scene's, and
  /// is stored there otherwise; the result is the same bit for bit either way.
  Evaluator(const Scene& scene, const Simulator& sim, EvalConfig config = {}, const EvalCache* cache = nullptr);
  ~Evaluator();
  Evaluator(const Evaluator&) = delete;  // its search trees point into its own point sets
  Evaluator& operator=(const Evaluator&) = delete;
  EvalMetrics evaluate(const GaussianMap& map, CoverageLabels* labels = nullptr) const;
  /// Same, for a bare point set (no rendering metrics).
  EvalMetrics evaluatePoints(const std::vector<Vec3f>& recon, CoverageLabels* labels = nullptr) const;

  const SurfaceSamples& gt() const { return gt_; }
  const std::vector<std::uint8_t>& observable() const { return observable_; }
  const std::vector<std::uint8_t>& isObject() const { return is_object_; }
  const ReachableSpace& reachable() const { return space_; }
  const std::vector<Frame>& heldOutViews() const { return views_; }
  const EvalConfig& config() const { return config_; }
  /// How the cache lookup went (kOff without a cache), and why the entry could not be stored
  /// (empty when it was, or when there was nothing to store).
  CacheOutcome cacheOutcome() const { return cache_outcome_; }
  const std::string& cacheError() const { return cache_error_; }

 private:
  const Scene& scene_;
  const Raycaster& rays_;
  EvalConfig config_;
  SurfaceSamples gt_;
  ReachableSpace space_;
  std::vector<std::uint8_t> observable_, is_object_;
  std::vector<Frame> views_;
  std::vector<Vec3f> obs_points_;
  CacheOutcome cache_outcome_ = CacheOutcome::kOff;
  std::string cache_error_;
  // The nearest-neighbour grids of gt_.points and obs_points_ (nearest_grid.h), made by the first
  // evaluation; evaluate() may run on several threads at once.
  mutable std::once_flag grids_once_;
  mutable std::shared_ptr<const NearestGrid> gt_grid_, obs_grid_;
};

/// Writes per-point coverage labels as a binary PLY (x, y, z, instance, observable, covered,
/// distance_m) for figures.
void writeCoverageLabels(const std::string& path, const Evaluator& ev, const CoverageLabels& labels);

/// What `occamview eval` prints: {scene, map} and the groups of a metrics.json budget entry
/// (evalMetricsJson: observable, all, object_observable, object_all, object_observable_by_class,
/// object_observable_by_instance, render, gaussians, recon_points).
std::string evaluationJson(const std::string& scene_name, const std::string& map_name, const EvalMetrics& m);

}  // namespace occamview
