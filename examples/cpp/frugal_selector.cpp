// `frugal`: the nearest candidate whose IG_geo is at least half the best one's. It trades a little
// information for shorter paths, the opposite of the geometric rule's argmax.

#include <occamview/selection/selector_registry.h>

#include <algorithm>
#include <memory>

#include "plugins.h"

namespace example {

namespace {

class FrugalSelector : public occamview::ViewSelector {
 public:
  occamview::Selection select(const occamview::SelectionContext& ctx, std::span<const occamview::Candidate> candidates) override {
    double best = 0;
    for (const auto& c : candidates) best = std::max(best, c.geo_gain);
    const Eigen::Vector3f here = ctx.current_T_W_C.translation();
    std::size_t chosen = occamview::argmaxGeoGain(candidates);
    float nearest = (candidates[chosen].T_W_C.translation() - here).norm();
    for (std::size_t i = 0; i < candidates.size(); ++i) {
      const float d = (candidates[i].T_W_C.translation() - here).norm();
      if (candidates[i].geo_gain >= kShare * best && d < nearest) {  // ties: the lower index stays
        chosen = i;
        nearest = d;
      }
    }
    occamview::Selection s;
    s.index = chosen;
    s.reason = occamview::SelectionReason::kExternal;
    s.scores = {{"frugal_distance_m", nearest}, {"frugal_ig_share", best > 0 ? candidates[chosen].geo_gain / best : 0.0}};
    return s;
  }
  std::string name() const override { return "frugal"; }

 private:
  static constexpr double kShare = 0.5;  ///< of the best IG_geo a candidate must reach
};

}  // namespace

std::unique_ptr<occamview::ViewSelector> makeFrugalSelector(const occamview::SelectorSetup&) {
  return std::make_unique<FrugalSelector>();
}

}  // namespace example
