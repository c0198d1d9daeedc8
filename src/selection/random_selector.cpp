// The `random` baseline: a uniform draw over the pool, from the episode seed's own stream.

#include <random>

#include "occamview/core/rng.h"
#include "occamview/selection/selector_registry.h"

namespace occamview {

namespace {

class RandomSelector : public ViewSelector {
 public:
  explicit RandomSelector(std::uint64_t seed) : rng_(rngStream(seed, RngStream::kRandomSelector)) {}
  Selection select(const SelectionContext&, std::span<const Candidate> candidates) override {
    Selection s;
    s.index = uniformIndex(rng_, candidates.size());  // (a reselection draws again)
    s.reason = SelectionReason::kRandom;
    s.scores = {{"geo", candidates[s.index].geo_gain}, {"geo_choice", static_cast<double>(argmaxGeoGain(candidates))}};
    return s;
  }
  std::string name() const override { return "random"; }

 private:
  std::mt19937_64 rng_;
};

}  // namespace

std::unique_ptr<ViewSelector> makeRandomSelector(const SelectorSetup& setup);
std::unique_ptr<ViewSelector> makeRandomSelector(const SelectorSetup& setup) {
  return std::make_unique<RandomSelector>(setup.seed);
}

}  // namespace occamview
