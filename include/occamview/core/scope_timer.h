#pragma once
// Wall-clock timing of a scope, for timings.json and the selection profile (outputs never depend
// on it).

#include <chrono>

namespace occamview {

using SteadyClock = std::chrono::steady_clock;

/// Seconds from t0 to now.
inline double secondsSince(SteadyClock::time_point t0) { return std::chrono::duration<double>(SteadyClock::now() - t0).count(); }

/// Adds the wall time of its scope to *slot (nothing when slot is null).
class ScopeTimer {
 public:
  explicit ScopeTimer(double* slot) : slot_(slot), t0_(SteadyClock::now()) {}
  ~ScopeTimer() {
    if (slot_) *slot_ += secondsSince(t0_);
  }
  ScopeTimer(const ScopeTimer&) = delete;
  ScopeTimer& operator=(const ScopeTimer&) = delete;

 private:
  double* slot_;
  SteadyClock::time_point t0_;
};

}  // namespace occamview
