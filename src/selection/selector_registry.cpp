#include "occamview/selection/selector_registry.h"

namespace occamview {

// One OCCAMVIEW_REGISTER line a strategy (core/registry.h); the factory lives in its own file.
SelectorRegistry& selectorRegistry() {
  static SelectorRegistry registry = [] {
    SelectorRegistry r("method", "a known selector");
    OCCAMVIEW_REGISTER(r, "geometric", makeGeometricSelector, "ActiveGAMER's argmax IG_geo, eq. 2")
    OCCAMVIEW_REGISTER(r, "occamview", makeOccamViewSelector, "proxy coverage on the geo-floor, eq. 9-15")
    OCCAMVIEW_REGISTER(r, "random", makeRandomSelector, "uniform over the pool, from the episode seed")
    OCCAMVIEW_REGISTER(r, "nearest", makeNearestSelector, "the candidate closest to the camera, ties by pool key")
    OCCAMVIEW_REGISTER(r, "ac-only", makeAcOnlySelector, "argmax AC of eq. 9 over the whole pool, OccamView's fallbacks")
    return r;
  }();
  return registry;
}

}  // namespace occamview
