#pragma once
// Statistics of the report: means with t-intervals, a paired bootstrap over scenes and the exact
// Wilcoxon signed-rank test.

#include <cstdint>
#include <vector>

namespace occamview {

double mean(const std::vector<double>& x);
/// Half-width of the two-sided 95 % t-interval of the mean (0 for fewer than 2 values).
double ci95HalfWidth(const std::vector<double>& x);
/// Two-sided Student t quantile t_{0.975, dof} (dof ≥ 1).
double tQuantile975(int dof);

struct Interval {
  double lo = 0, hi = 0;
};
/// Percentile bootstrap 95 % interval of the mean: `resamples` draws of x with replacement
/// (seeded; the same input gives the same interval).
Interval bootstrapMeanCi(const std::vector<double>& x, int resamples = 10000, std::uint64_t seed = 0);

/// Two-sided p-value of the Wilcoxon signed-rank test that the paired differences d are
/// centred on 0. Exact (all 2^n sign patterns, ties by mid-ranks) for n ≤ 20 non-zero
/// differences, normal approximation above; zeros are dropped (Wilcoxon's rule). 1 when none remain.
double wilcoxonSignedRankP(const std::vector<double>& d);

}  // namespace occamview
