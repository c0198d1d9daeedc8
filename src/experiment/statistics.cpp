#include "occamview/experiment/statistics.h"

#include <algorithm>
#include <cmath>
#include <random>

namespace occamview {

double mean(const std::vector<double>& x) {
  if (x.empty()) return std::nan("");
  double s = 0;
  for (double v : x) s += v;
  return s / static_cast<double>(x.size());
}

double tQuantile975(int dof) {
  static const double table[] = {12.706, 4.303, 3.182, 2.776, 2.571, 2.447, 2.365, 2.306, 2.262, 2.228,
                                 2.201,  2.179, 2.160, 2.145, 2.131, 2.120, 2.110, 2.101, 2.093, 2.086,
                                 2.080,  2.074, 2.069, 2.064, 2.060, 2.056, 2.052, 2.048, 2.045, 2.042};
  if (dof < 1) return std::nan("");
  if (dof <= 30) return table[dof - 1];
  return 1.959964 + 2.37 / dof;  // Cornish–Fisher tail, within 0.002 of the exact value above 30
}

double ci95HalfWidth(const std::vector<double>& x) {
  if (x.size() < 2) return 0;
  const double m = mean(x);
  double ss = 0;
  for (double v : x) ss += (v - m) * (v - m);
  const double sd = std::sqrt(ss / static_cast<double>(x.size() - 1));
  return tQuantile975(static_cast<int>(x.size()) - 1) * sd / std::sqrt(static_cast<double>(x.size()));
}

Interval bootstrapMeanCi(const std::vector<double>& x, int resamples, std::uint64_t seed) {
  if (x.empty()) return {std::nan(""), std::nan("")};
  std::mt19937_64 rng(seed * 0x9E3779B97F4A7C15ull + 99);
  std::vector<double> means(static_cast<std::size_t>(resamples));
  for (auto& m : means) {
    double s = 0;
    for (std::size_t i = 0; i < x.size(); ++i) s += x[rng() % x.size()];
    m = s / static_cast<double>(x.size());
  }
  std::sort(means.begin(), means.end());
  auto q = [&](double p) {
    const double pos = p * static_cast<double>(means.size() - 1);
    const auto i = static_cast<std::size_t>(std::floor(pos));
    const auto j = std::min(i + 1, means.size() - 1);
    return means[i] + (pos - static_cast<double>(i)) * (means[j] - means[i]);
  };
  return {q(0.025), q(0.975)};
}

double wilcoxonSignedRankP(const std::vector<double>& d_in) {
  std::vector<double> d;
  for (double v : d_in)
    if (v != 0 && std::isfinite(v)) d.push_back(v);
  const std::size_t n = d.size();
  if (n == 0) return 1.0;
  // Mid-ranks of |d|.
  std::vector<std::size_t> order(n);
  for (std::size_t i = 0; i < n; ++i) order[i] = i;
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return std::abs(d[a]) < std::abs(d[b]); });
  std::vector<double> rank(n);
  for (std::size_t i = 0; i < n;) {
    std::size_t j = i;
    while (j + 1 < n && std::abs(d[order[j + 1]]) == std::abs(d[order[i]])) ++j;
    for (std::size_t k = i; k <= j; ++k) rank[order[k]] = 0.5 * static_cast<double>(i + j) + 1.0;
    i = j + 1;
  }
  double w_plus = 0, total = 0;
  for (std::size_t i = 0; i < n; ++i) {
    total += rank[i];
    if (d[i] > 0) w_plus += rank[i];
  }
  const double w = std::min(w_plus, total - w_plus);
  if (n <= 20) {
    // Exact: the share of the 2^n sign patterns with a statistic at least as extreme.
    const std::uint64_t patterns = 1ull << n;
    std::uint64_t extreme = 0;
    for (std::uint64_t m = 0; m < patterns; ++m) {
      double wp = 0;
      for (std::size_t i = 0; i < n; ++i)
        if ((m >> i) & 1u) wp += rank[i];
      if (std::min(wp, total - wp) <= w + 1e-9) ++extreme;
    }
    return std::min(1.0, static_cast<double>(extreme) / static_cast<double>(patterns));
  }
  const double nn = static_cast<double>(n);
  const double mu = nn * (nn + 1) / 4, sigma = std::sqrt(nn * (nn + 1) * (2 * nn + 1) / 24);
  const double z = (w - mu + 0.5) / sigma;
  return std::min(1.0, std::erfc(-z / std::sqrt(2.0)));
}

}  // namespace occamview
