// The `ac-only` baseline, the paper's "proxy alone" reading: argmax of the occlusion-aware proxy
// coverage AC (eq. 9) over the whole pool, no geo-floor, no IG_geo term; ties by the lower index.
// It falls back to the geometric choice exactly where OccamView does: no object in memory, no
// proxy voxel of a confident object, or AC = 0 at every candidate.

#include <algorithm>

#include "occamview/objects/object_memory.h"
#include "occamview/selection/selector_registry.h"

namespace occamview {

namespace {

class AcOnlySelector : public ViewSelector {
 public:
  AcOnlySelector(OccamViewConfig config, int num_threads) : config_(std::move(config)), num_threads_(num_threads) {}

  Selection select(const SelectionContext& ctx, std::span<const Candidate> candidates) override {
    Selection s;
    diag_ = {};
    const std::size_t geo_choice = argmaxGeoGain(candidates);
    auto fallback = [&](const char* why) {
      s.index = geo_choice;
      s.reason = SelectionReason::kFallback;
      s.note = why;
      s.scores = {{"geo", candidates[geo_choice].geo_gain}, {"geo_choice", static_cast<double>(geo_choice)}};
      return s;
    };
    if (!ctx.objects || ctx.objects->empty()) return fallback("memory_empty");
    const auto& proxies = extractor_.extract(*ctx.objects, ctx.grid, config_.proxy);
    double voxels = 0;
    for (const auto& p : proxies)
      if (p.weight >= config_.tau_conf) voxels += static_cast<double>(p.voxels.size());
    if (voxels == 0) return fallback("no_proxy_voxels");
    const std::vector<double> ac = proxyCoverage(proxies, ctx.grid, ctx.camera, candidates, config_, num_threads_);
    const std::size_t best = static_cast<std::size_t>(std::max_element(ac.begin(), ac.end()) - ac.begin());  // first max
    if (ac[best] == 0) {
      fallback("zero_coverage");
      diag_.candidate_ac = ac;
      return s;
    }
    s.index = best;
    s.reason = best == geo_choice ? SelectionReason::kGeometric : SelectionReason::kObjectCoverage;
    diag_.candidate_ac = ac;
    s.scores = {{"geo", candidates[best].geo_gain},
                {"ac", ac[best]},
                {"geo_choice", static_cast<double>(geo_choice)},
                {"geo_choice_ac", ac[geo_choice]},
                {"proxy_voxels", voxels}};
    return s;
  }
  std::string name() const override { return "ac-only"; }
  bool needsObjectMemory() const override { return true; }
  const SelectionDiagnostics& diagnostics() const override { return diag_; }

 private:
  SelectionDiagnostics diag_;
  OccamViewConfig config_;
  int num_threads_ = 0;
  ProxyExtractor extractor_;
};

}  // namespace

std::unique_ptr<ViewSelector> makeAcOnlySelector(const SelectorSetup& setup);
std::unique_ptr<ViewSelector> makeAcOnlySelector(const SelectorSetup& setup) {
  return std::make_unique<AcOnlySelector>(setup.occamview, setup.num_threads);
}

}  // namespace occamview
