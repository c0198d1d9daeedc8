#pragma once
// Wall-clock timing of a scope, for timings.json and the selection profile (outputs never depend
// on it).

#include <chrono>

namespace occamview {

using SteadyClock = std::chrono::steady_clock;

/// Seconds from t0 to now.
inline double secondsSince(SteadyClock::time_point t0) { return std::chrono::duration<double>(SteadyClock::now() - t0).count(); }

/// Adds the wall time of its scope to *slot, and to each further slot given (a phase that is part
/// of several: detection is part of selection and of planning); null slots are skipped. The one
/// way an episode times its phases.
class ScopeTimer {
 public:
  explicit ScopeTimer(double* slot, double* also = nullptr, double* and_also = nullptr)
      : slots_{slot, also, and_also}, t0_(SteadyClock::now()) {}
  ~ScopeTimer() {
    const double s = secondsSince(t0_);
    for (double* slot : slots_)
      if (slot) *slot += s;
  }
  ScopeTimer(const ScopeTimer&) = delete;
  ScopeTimer& operator=(const ScopeTimer&) = delete;

 private:
  double* slots_[3];
  SteadyClock::time_point t0_;
};

}  // namespace occamview
