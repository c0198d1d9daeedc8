#pragma once
// The view selectors, by the name `method` gives them. A selector is one file under
// src/selection/ that defines its factory, plus one OCCAMVIEW_REGISTER line in
// selector_registry.cpp; nothing else in the episode or the config names it.

#include <cstdint>
#include <memory>
#include <string>

#include "occamview/core/registry.h"
#include "occamview/selection/occamview_selector.h"
#include "occamview/selection/view_selector.h"

namespace occamview {

/// What a selector may be built from. Everything comes from the episode config; a selector takes
/// what it needs (its own fields, a seed for its random stream, the thread count).
struct SelectorSetup {
  OccamViewConfig occamview;  ///< the occamview.* settings (λ, τ, τ_conf, proxies, frustum, …)
  std::uint64_t seed = 0;     ///< the episode seed
  int num_threads = 0;        ///< OpenMP threads (0 = default); never changes a result
};

using SelectorRegistry = Registry<ViewSelector, SelectorSetup>;

/// Every built-in selector: geometric, occamview, random, nearest, ac-only.
/// One registry in the process (a function-local static of libOccamView, built with the built-ins on
/// first use, so no static-initialisation order matters); a program adds its own with OCCAMVIEW_REGISTER.
SelectorRegistry& selectorRegistry();

}  // namespace occamview
