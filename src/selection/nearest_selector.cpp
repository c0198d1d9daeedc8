// The `nearest` baseline: the candidate whose position is closest to the camera (Euclidean, in
// double), ties by the lower index, which is the lower pool key.

#include "occamview/selection/selector_registry.h"

namespace occamview {

namespace {

class NearestSelector : public ViewSelector {
 public:
  Selection select(const SelectionContext& context, std::span<const Candidate> candidates) override {
    const std::size_t geo_choice = argmaxGeoGain(candidates);  // (throws for an empty pool)
    const Vec3d here = context.current_T_W_C.translation().cast<double>();
    std::size_t best = 0;
    double best_d2 = (candidates[0].T_W_C.translation().cast<double>() - here).squaredNorm();
    for (std::size_t i = 1; i < candidates.size(); ++i) {
      const double d2 = (candidates[i].T_W_C.translation().cast<double>() - here).squaredNorm();
      if (d2 < best_d2) {  // strict: ties keep the lower index
        best_d2 = d2;
        best = i;
      }
    }
    Selection s;
    s.index = best;
    s.reason = SelectionReason::kNearest;
    s.scores = {
        {"geo", candidates[best].geo_gain}, {"distance_m", std::sqrt(best_d2)}, {"geo_choice", static_cast<double>(geo_choice)}};
    return s;
  }
  std::string name() const override { return "nearest"; }
};

}  // namespace

std::unique_ptr<ViewSelector> makeNearestSelector(const SelectorSetup& setup);
std::unique_ptr<ViewSelector> makeNearestSelector(const SelectorSetup&) { return std::make_unique<NearestSelector>(); }

}  // namespace occamview
