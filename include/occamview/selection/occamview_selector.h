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
#include "occamview/selection/floor_rule.h"
#include "occamview/selection/occamview_config.h"
#include "occamview/selection/proxy_coverage.h"
#include "occamview/selection/view_selector.h"

namespace occamview {

namespace detail {
struct StepProxies;  // the proxies that count, as arrays for the vectorised tests (proxy_walk.h)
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
  /// The diagnostics: candidate_ac, C_floor (floor_set, empty on fallback) and the chosen view's
  /// AC by object (chosen_credit).
  Selection select(const SelectionContext& context, std::span<const Candidate> candidates) override;
  std::string name() const override { return "occamview"; }
  bool needsObjectMemory() const override { return true; }
  const OccamViewConfig& config() const { return config_; }
  void setProfile(SelectionProfile* profile) override { profile_ = profile; }
  const SelectionDiagnostics& diagnostics() const override { return diag_; }
  /// The caches' key of a candidate pose: position and rotation quaternion (w, x, y, z).
  using PoseKey = std::array<float, 7>;

 private:
  struct Coverage;     // AC (eq. 9) as one select() computed it
  struct FloorChoice;  // the choice on C_floor (eq. 10, 13) and its normalised scores
  double* slot(double SelectionProfile::*field) const { return profile_ ? &(profile_->*field) : nullptr; }
  /// The proxies (eq. 6–8) and their arrays for this planning step; the caches are kept when the
  /// frame index, the grid's revision and the memory are those of the last call.
  void refreshStep(const SelectionContext& ctx);
  /// Exact AC (bound = false) or its ray-free upper bound (true) into out[i] for i in `which`,
  /// through `cache` (keyed by pose).
  void scoreInto(const SelectionContext& ctx, std::span<const Candidate> candidates, std::vector<double>& out,
                 std::map<PoseKey, double>& cache, bool bound, const std::vector<std::size_t>& which);
  Coverage exactCoverage(const SelectionContext& ctx, std::span<const Candidate> candidates);
  Coverage prunedCoverage(const SelectionContext& ctx, std::span<const Candidate> candidates, const std::vector<double>& geo_hat);
  FloorChoice chooseOnFloor(const Coverage& cov, const std::vector<double>& geo_hat, double ac_max) const;
  void creditChosen(const SelectionContext& ctx, const Candidate& chosen);

  SelectionProfile* profile_ = nullptr;
  SelectionDiagnostics diag_;
  OccamViewConfig config_;
  int num_threads_ = 0;
  // Per planning step (see select): proxies and AC by candidate pose.
  int cache_frame_ = -1;
  std::uint64_t cache_hash_ = 0;
  ProxyExtractor proxies_;  // across steps: keeps what is still UNK of unchanged objects' proxies
  const std::vector<ObjectProxy>* cache_proxies_ = nullptr;
  std::unique_ptr<detail::StepProxies> cache_arrays_;
  std::map<PoseKey, double> cache_ac_, cache_bound_;
};

}  // namespace occamview
