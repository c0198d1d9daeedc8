// This example's strategies, registered into OccamView's registries with the line the built-in
// ones use (src/selection/selector_registry.cpp, src/objects/detector_registry.cpp). Each line
// declares the factory, defined in its own file, and adds it by name.

#include "plugins.h"

#include <occamview/objects/detector_registry.h>
#include <occamview/selection/selector_registry.h>

namespace example {

void registerPlugins() {
  OCCAMVIEW_REGISTER(occamview::selectorRegistry(), "frugal", makeFrugalSelector,
                     "the nearest candidate with at least half the best IG_geo (examples/cpp)")
  OCCAMVIEW_REGISTER(occamview::detectorRegistry(), "near-depth", makeNearDepthDetector,
                     "one box around what is nearer than 1.5 m, from depth alone (examples/cpp)")
}

}  // namespace example
