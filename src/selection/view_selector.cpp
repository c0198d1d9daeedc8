#include "occamview/selection/view_selector.h"

#include "occamview/core/error.h"
#include "occamview/selection/selector_registry.h"

namespace occamview {

const char* toString(SelectionReason r) {
  switch (r) {
    case SelectionReason::kGeometric:
      return "geometric";
    case SelectionReason::kObjectCoverage:
      return "object_coverage";
    case SelectionReason::kFallback:
      return "fallback";
    case SelectionReason::kRandom:
      return "random";
    case SelectionReason::kNearest:
      return "nearest";
    case SelectionReason::kExternal:
      return "external";
  }
  return "?";
}

const SelectionDiagnostics& ViewSelector::diagnostics() const {
  static const SelectionDiagnostics none;
  return none;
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

namespace occamview {

std::unique_ptr<ViewSelector> makeGeometricSelector(const SelectorSetup& setup);
std::unique_ptr<ViewSelector> makeGeometricSelector(const SelectorSetup&) { return std::make_unique<GeometricSelector>(); }

}  // namespace occamview
