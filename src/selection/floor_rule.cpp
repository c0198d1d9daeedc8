#include "occamview/selection/floor_rule.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace occamview {

std::vector<double> normaliseScores(const std::vector<double>& x, ScoreNormalisation mode) {
  std::vector<double> out(x.size(), 0.0);
  if (x.empty()) return out;
  const auto [mn, mx] = std::minmax_element(x.begin(), x.end());
  for (std::size_t i = 0; i < x.size(); ++i) {
    if (mode == ScoreNormalisation::kMax)
      out[i] = *mx > 0 ? x[i] / *mx : 0.0;
    else
      out[i] = *mx > *mn ? (x[i] - *mn) / (*mx - *mn) : 0.0;
  }
  return out;
}

std::vector<std::size_t> geoFloor(const std::vector<double>& geo_hat, double tau) {
  const double g_star = *std::max_element(geo_hat.begin(), geo_hat.end());  // eq. 11
  std::vector<std::size_t> floor;
  for (std::size_t i = 0; i < geo_hat.size(); ++i)
    if (geo_hat[i] >= tau * g_star) floor.push_back(i);  // eq. 12
  return floor;
}

std::size_t floorArgmax(const std::vector<std::size_t>& floor, const std::vector<double>& geo_hat,
                        const std::vector<double>& ac_hat, double lambda, double* best_score) {
  std::size_t best = floor.front();
  double best_s = -1;
  for (std::size_t i : floor) {
    const double score = geo_hat[i] + lambda * ac_hat[i];  // eq. 10
    if (score > best_s) {                                  // eq. 13; strict: ties keep the lowest index
      best_s = score;
      best = i;
    }
  }
  if (best_score) *best_score = best_s;
  return best;
}

// At each end of [m_lo, m_hi]: the first-index argmax of the pessimistic scores ĝeo + λ·lo/M,
// ahead of every other member's optimistic score ĝeo + λ·hi/M by a relative margin, and the same
// member at both ends. Each difference (ĝeo_w − ĝeo_o) + λ·(lo_w − hi_o)/M is linear in 1/M, so it
// keeps its sign between the ends, and it bounds the true difference from below for any AC in
// the brackets.
std::size_t floorWinner(const std::vector<std::size_t>& floor, const std::vector<double>& geo_hat, const std::vector<double>& lo,
                        const std::vector<double>& hi, double lambda, double m_lo, double m_hi) {
  constexpr std::size_t kNone = std::numeric_limits<std::size_t>::max();
  std::size_t winner = floor.size();
  for (const double m : {m_lo, m_hi}) {
    std::size_t w = floor.size();
    double ws = -1;
    for (std::size_t k = 0; k < floor.size(); ++k) {
      const double score = geo_hat[floor[k]] + lambda * (lo[floor[k]] / m);
      if (score > ws) {
        ws = score;
        w = k;
      }
    }
    double second = -std::numeric_limits<double>::infinity();
    for (std::size_t k = 0; k < floor.size(); ++k) {
      if (k != w) second = std::max(second, geo_hat[floor[k]] + lambda * (hi[floor[k]] / m));
    }
    if (w == floor.size() || (winner != floor.size() && w != winner)) return kNone;
    if (!(ws - second > kFloorWinMargin * (1.0 + std::abs(ws)))) return kNone;
    winner = w;
  }
  return floor[winner];
}

bool floorChoiceIsDecided(const std::vector<std::size_t>& floor, const std::vector<double>& geo_hat,
                          const std::vector<double>& ac, double lambda, double m_lo, double m_hi) {
  return floorWinner(floor, geo_hat, ac, ac, lambda, m_lo, m_hi) != std::numeric_limits<std::size_t>::max();
}

}  // namespace occamview
