#pragma once
// How the selector's objects are localised (ablation-proxy), by the name
// `occamview.proxy_variant` gives them: `detected` (the memory as detected, the method itself),
// `gt-box` (the ground-truth boxes of the instances behind each memory object) and
// `random-center` (each object's box moved to an observed OCC voxel drawn at random). One
// OCCAMVIEW_PROXY_VARIANT line in proxy_localisation.cpp each.

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "occamview/core/aabb.h"
#include "occamview/core/registry.h"
#include "occamview/objects/object_memory.h"
#include "occamview/occupancy/occupancy_grid.h"

namespace occamview {

class ProxyLocalisation {
 public:
  virtual ~ProxyLocalisation() = default;
  /// The memory the selector reads at this planning step, made from the detected one.
  virtual const ObjectMemory& selectionMemory(const ObjectMemory& detected, const OccupancyGrid& grid) = 0;
  /// The memory the last selectionMemory call returned (`detected` before any call, for the
  /// detected variant; an empty memory for the others).
  virtual const ObjectMemory& lastSelectionMemory(const ObjectMemory& detected) const = 0;
};

struct ProxyLocalisationSetup {
  std::vector<Aabb> instance_boxes_W;  ///< gt-box: the ground-truth box of every scene instance id
  ObjectMemoryConfig memory;           ///< the memory's own settings
  std::uint64_t seed = 0;              ///< random-center: the episode seed
};

using ProxyLocalisationRegistry = Registry<ProxyLocalisation, ProxyLocalisationSetup>;

/// detected, random-center, gt-box.
/// One registry in the process (a function-local static of libOccamView, built with the built-ins on
/// first use, so no static-initialisation order matters); a program adds its own with OCCAMVIEW_REGISTER.
ProxyLocalisationRegistry& proxyLocalisationRegistry();

}  // namespace occamview
