#pragma once
// The OccamView selector (paper §Method): occlusion-aware proxy coverage AC (eq. 9), normalised
// scores combined as S = IG^_geo + λ·AC^ (eq. 10), restricted to the geo-floor
// C_floor = {c : IG^_geo(c) ≥ τ·max IG^_geo} (eq. 11–13, guarantee eq. 14), with the fallback to
// the geometric choice (eq. 15).

#include <array>
#include <map>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "occamview/objects/object_memory.h"
#include "occamview/selection/view_selector.h"

namespace occamview {

enum class ScoreNormalisation {
  kMax,     ///< x / max over the candidate set (the paper's "fraction of the current maximum"); default
  kMinMax,  ///< (x − min) / (max − min)
};

struct OccamViewConfig {
  double lambda = 0.5;   ///< λ of eq. 10
  double tau = 0.85;     ///< τ of eq. 12
  /// τ_conf: objects with w_j below this are not used (eq. 9's A_t). 0.5, above η_det = 0.25: an
  /// object counts once one detection of it was confident (the oracle: ≈ 700 visible pixels,
  /// 1.4 % of a 300×170 view; YOLOX: a clear box).
  double tau_conf = 0.5;
  ScoreNormalisation normalisation = ScoreNormalisation::kMax;
  double near_m = 0.2;   ///< frustum depth range of eq. 9 (the sensor's)
  double far_m = 10.0;
  bool occlusion = true;  ///< false: vis ≡ 1 (ablation no-occlusion)
  bool outward = true;    ///< false: outward test ≡ 1 (ablation no-outward)
  /// true: compute the exact AC only where the choice needs it (the positions of C_floor, then
  /// positions in decreasing order of an upper bound until the largest exact AC reaches the next
  /// bound, or until the floor's winner is the same for every maximum the bounds still allow; see
  /// select). Same choice, reason, floor and ACs as false, which computes AC at every candidate; the
  /// winner's ac_hat and s are NaN when the exact maximum was not needed. Only with division by the
  /// maximum (min–max needs every AC).
  bool prune = true;
  ProxyConfig proxy;
  void validate() const;
};

/// AC(c) of eq. 9 for every candidate. Visibility and the outward test depend only on the camera
/// centre and are computed once per distinct position; parallel over positions, deterministic.
/// AC = Σ_j w_j · (count of U_j's voxels passing the three indicators), summed in object order.
std::vector<double> proxyCoverage(const std::vector<ObjectProxy>& proxies, const OccupancyGrid& grid,
                                  const PinholeCamera& camera, std::span<const Candidate> candidates,
                                  const OccamViewConfig& config, int num_threads = 0);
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

/// Normalised to [0, 1] over the set as `mode` says (all zero when the set is constant at 0).
std::vector<double> normaliseScores(const std::vector<double>& x, ScoreNormalisation mode);
/// C_floor (eq. 11–12): the indices whose normalised IG_geo (normaliseScores) is ≥ τ · the best
/// of them, in index order. `geo_hat` must not be empty.
std::vector<std::size_t> geoFloor(const std::vector<double>& geo_hat, double tau);
/// Whether one member of `floor` wins eq. 13 (ĝeo + λ·AC/M, first index on ties) for every
/// normaliser M in [m_lo, m_hi] (division by the maximum, M > 0), ahead of every other member by a
/// relative margin of 1e-9. Pruning uses it to stop before the exact maximum AC is known.
bool floorChoiceIsDecided(const std::vector<std::size_t>& floor, const std::vector<double>& geo_hat,
                          const std::vector<double>& ac, double lambda, double m_lo, double m_hi);
/// The same with each candidate's AC only bracketed, AC_i ∈ [lo[i], hi[i]]: the candidate that wins
/// eq. 13 for every such AC and every M in [m_lo, m_hi] by the same margin, or SIZE_MAX when none
/// is sure to. With lo = hi = ac it decides exactly when floorChoiceIsDecided does.
std::size_t floorWinner(const std::vector<std::size_t>& floor, const std::vector<double>& geo_hat,
                        const std::vector<double>& lo, const std::vector<double>& hi, double lambda, double m_lo,
                        double m_hi);

namespace detail {
struct StepProxies;  // the proxies that count, as arrays for the vectorised tests (selector .cpp)
}  // namespace detail

class OccamViewSelector : public ViewSelector {
 public:
  explicit OccamViewSelector(OccamViewConfig config = {}, int num_threads = 0);
  ~OccamViewSelector() override;
  /// A reselection with the same frame index, grid states and memory (a planning step after an
  /// unreachable target) reuses the proxies and the ACs of candidates already scored.
  /// candidate_ac holds the exact AC where it was computed and NaN where pruning showed it cannot
  /// matter (config.prune). scores: geo, ac, ac_hat, s, floor_size, geo_choice, objects,
  /// objects_used, proxy_voxels, ac_positions (positions walked), positions, and ac_max_upper
  /// (the upper end of the maximum's bracket) when the choice was decided without the exact maximum;
  /// note: the fallback reason (memory_empty, no_proxy_voxels, zero_coverage) or empty.
  Selection select(const SelectionContext& context, std::span<const Candidate> candidates) override;
  std::string name() const override { return "occamview"; }
  bool needsObjectMemory() const override { return true; }
  const OccamViewConfig& config() const { return config_; }
  void setProfile(SelectionProfile* profile) override { profile_ = profile; }

 private:
  SelectionProfile* profile_ = nullptr;
  OccamViewConfig config_;
  int num_threads_ = 0;
  // Per planning step (see select): proxies and AC by candidate pose.
  int cache_frame_ = -1;
  std::uint64_t cache_hash_ = 0;
  ProxyExtractor proxies_;  // across steps: keeps what is still UNK of unchanged objects' proxies
  const std::vector<ObjectProxy>* cache_proxies_ = nullptr;
  std::unique_ptr<detail::StepProxies> cache_arrays_;
  std::map<std::array<float, 7>, double> cache_ac_, cache_bound_;
};

}  // namespace occamview
