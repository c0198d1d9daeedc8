#include "occamview/objects/proxy_localisation.h"

#include <random>

#include "occamview/core/rng.h"

namespace occamview {

namespace {

class DetectedLocalisation : public ProxyLocalisation {
 public:
  const ObjectMemory& selectionMemory(const ObjectMemory& detected, const OccupancyGrid&) override { return detected; }
  const ObjectMemory& lastSelectionMemory(const ObjectMemory& detected) const override { return detected; }
};

// Ground-truth boxes of the instances behind the detections so far; a false positive (no
// instance) has no ground truth and is left out.
class GtBoxLocalisation : public ProxyLocalisation {
 public:
  explicit GtBoxLocalisation(const ProxyLocalisationSetup& s) : boxes_(s.instance_boxes_W), memory_(s.memory) {}
  const ObjectMemory& selectionMemory(const ObjectMemory& detected, const OccupancyGrid&) override {
    std::vector<ObjectEntry> entries;
    for (const auto& o : detected.objects()) {
      Aabb box;
      bool any = false;
      for (auto id : o.instances) {
        if (id < 0 || static_cast<std::size_t>(id) >= boxes_.size()) continue;
        const Aabb& b = boxes_[static_cast<std::size_t>(id)];
        if (!any) {
          box = b;
        } else {
          box.min = box.min.cwiseMin(b.min);
          box.max = box.max.cwiseMax(b.max);
        }
        any = true;
      }
      if (!any) continue;
      ObjectEntry e = o;
      e.extent_min_W = box.min.cast<double>();
      e.extent_max_W = box.max.cast<double>();
      e.centroid_W = 0.5 * (e.extent_min_W + e.extent_max_W);
      entries.push_back(e);
    }
    memory_.setObjects(std::move(entries));
    return memory_;
  }
  const ObjectMemory& lastSelectionMemory(const ObjectMemory&) const override { return memory_; }

 private:
  std::vector<Aabb> boxes_;
  ObjectMemory memory_;
};

// The same boxes, each centre drawn once (when the object first appears) among the observed OCC
// voxels of that moment.
class RandomCenterLocalisation : public ProxyLocalisation {
 public:
  explicit RandomCenterLocalisation(const ProxyLocalisationSetup& s)
      : memory_(s.memory), rng_(rngStream(s.seed, RngStream::kRandomCenter)) {}
  const ObjectMemory& selectionMemory(const ObjectMemory& detected, const OccupancyGrid& grid) override {
    if (centres_.size() < detected.objects().size()) {
      std::vector<std::size_t> occ;  // the grid does not change while the new objects draw
      for (std::size_t i = 0; i < grid.numVoxels(); ++i)
        if (grid.stateLinear(i) == VoxelState::kOccupied) occ.push_back(i);
      while (!occ.empty() && centres_.size() < detected.objects().size())
        centres_.push_back(grid.center(grid.fromLinear(occ[rng_() % occ.size()])));
    }
    std::vector<ObjectEntry> entries;
    for (std::size_t j = 0; j < detected.objects().size() && j < centres_.size(); ++j) {
      ObjectEntry e = detected.objects()[j];
      const Vec3d shift = centres_[j] - e.centroid_W;
      e.centroid_W += shift;
      e.extent_min_W += shift;
      e.extent_max_W += shift;
      entries.push_back(e);
    }
    memory_.setObjects(std::move(entries));
    return memory_;
  }
  const ObjectMemory& lastSelectionMemory(const ObjectMemory&) const override { return memory_; }

 private:
  ObjectMemory memory_;
  std::mt19937_64 rng_;
  std::vector<Vec3d> centres_;  // one per memory object, in memory order
};

}  // namespace

// One line a variant: its config name, how it is made, what it is.
#define OCCAMVIEW_PROXY_VARIANT(name, type, doc) \
  r.add(name, doc,                               \
        [](const ProxyLocalisationSetup& s) -> std::unique_ptr<ProxyLocalisation> { return std::make_unique<type>(s); })

ProxyLocalisationRegistry& proxyLocalisationRegistry() {
  static ProxyLocalisationRegistry registry = [] {
    ProxyLocalisationRegistry r("occamview.proxy_variant", "");
    r.add("detected", "the object memory as detected (the method)",
          [](const ProxyLocalisationSetup&) -> std::unique_ptr<ProxyLocalisation> {
            return std::make_unique<DetectedLocalisation>();
          });
    OCCAMVIEW_PROXY_VARIANT("random-center", RandomCenterLocalisation, "each box moved to a random observed OCC voxel");
    OCCAMVIEW_PROXY_VARIANT("gt-box", GtBoxLocalisation, "the ground-truth boxes of the detected instances");
    return r;
  }();
  return registry;
}

#undef OCCAMVIEW_PROXY_VARIANT

}  // namespace occamview
