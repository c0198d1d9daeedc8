#include "occamview/selection/selector_registry.h"

namespace occamview {

// One line a selector: its config name, its factory (defined in its own file) and what it is.
#define OCCAMVIEW_SELECTOR(name, factory, doc)                           \
  {                                                                      \
    std::unique_ptr<ViewSelector> factory(const SelectorSetup& setup);   \
    r.add(name, doc, factory);                                           \
  }

const SelectorRegistry& selectorRegistry() {
  static const SelectorRegistry registry = [] {
    SelectorRegistry r("method", "a known selector");
    OCCAMVIEW_SELECTOR("geometric", makeGeometricSelector, "ActiveGAMER's argmax IG_geo, eq. 2")
    OCCAMVIEW_SELECTOR("occamview", makeOccamViewSelector, "proxy coverage on the geo-floor, eq. 9-15")
    OCCAMVIEW_SELECTOR("random", makeRandomSelector, "uniform over the pool, from the episode seed")
    OCCAMVIEW_SELECTOR("nearest", makeNearestSelector, "the candidate closest to the camera, ties by pool key")
    OCCAMVIEW_SELECTOR("ac-only", makeAcOnlySelector, "argmax AC of eq. 9 over the whole pool, OccamView's fallbacks")
    return r;
  }();
  return registry;
}

#undef OCCAMVIEW_SELECTOR

}  // namespace occamview
