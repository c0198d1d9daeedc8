#include "occamview/selection/view_selector.h"

#include "occamview/core/error.h"

namespace occamview {

const char* toString(SelectionReason r) {
  switch (r) {
    case SelectionReason::kGeometric: return "geometric";
    case SelectionReason::kObjectCoverage: return "object_coverage";
    case SelectionReason::kFallback: return "fallback";
  }
  return "?";
}

std::size_t argmaxGeoGain(std::span<const Candidate> candidates) {
  if (candidates.empty()) throw ConfigError("view selection: no candidates to choose from");
  std::size_t best = 0;
  for (std::size_t i = 1; i < candidates.size(); ++i) {
    if (candidates[i].geo_gain > candidates[best].geo_gain) best = i;  // strict: ties keep the lower index
  }
  return best;
}

Selection GeometricSelector::select(const SelectionContext&, std::span<const Candidate> candidates) {
  Selection s;
  s.index = argmaxGeoGain(candidates);
  s.reason = SelectionReason::kGeometric;
  s.scores = {{"geo", candidates[s.index].geo_gain}};
  return s;
}

}  // namespace occamview
