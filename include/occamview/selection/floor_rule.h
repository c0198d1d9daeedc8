#pragma once
// The geo-floor rule of OccamView (paper eq. 10–14): scores normalised over the candidate set, the
// floor C_floor = {c : IG^_geo(c) ≥ τ·max IG^_geo}, and the winner of S = IG^_geo + λ·AC^ on it,
// also when each AC is only known to lie in a bracket (what the selector's pruning needs).

#include <cstddef>
#include <vector>

namespace occamview {

enum class ScoreNormalisation {
  kMax,     ///< x / max over the candidate set (the paper's "fraction of the current maximum"); default
  kMinMax,  ///< (x − min) / (max − min)
};

/// The relative margin by which a winner decided on brackets must lead every other floor member
/// (|S| ≤ 1 + λ, so 1e-9 is far above the rounding of the sums and far below any real difference).
inline constexpr double kFloorWinMargin = 1e-9;

/// Normalised to [0, 1] over the set as `mode` says (all zero when the set is constant at 0).
std::vector<double> normaliseScores(const std::vector<double>& x, ScoreNormalisation mode);
/// C_floor (eq. 11–12): the indices whose normalised IG_geo (normaliseScores) is ≥ τ · the best
/// of them, in index order. `geo_hat` must not be empty.
std::vector<std::size_t> geoFloor(const std::vector<double>& geo_hat, double tau);
/// eq. 10 and 13 with AC^ known: the member of `floor` with the largest ĝeo + λ·AC^ (strictly
/// larger: ties keep the lowest index). `floor` must not be empty.
std::size_t floorArgmax(const std::vector<std::size_t>& floor, const std::vector<double>& geo_hat,
                        const std::vector<double>& ac_hat, double lambda, double* best_score = nullptr);
/// Whether one member of `floor` wins eq. 13 (ĝeo + λ·AC/M, first index on ties) for every
/// normaliser M in [m_lo, m_hi] (division by the maximum, M > 0), ahead of every other member by
/// kFloorWinMargin. Pruning uses it to stop before the exact maximum AC is known.
bool floorChoiceIsDecided(const std::vector<std::size_t>& floor, const std::vector<double>& geo_hat,
                          const std::vector<double>& ac, double lambda, double m_lo, double m_hi);
/// The same with each candidate's AC only bracketed, AC_i ∈ [lo[i], hi[i]]: the candidate that wins
/// eq. 13 for every such AC and every M in [m_lo, m_hi] by the same margin, or SIZE_MAX when none
/// is sure to. With lo = hi = ac it decides exactly when floorChoiceIsDecided does.
std::size_t floorWinner(const std::vector<std::size_t>& floor, const std::vector<double>& geo_hat, const std::vector<double>& lo,
                        const std::vector<double>& hi, double lambda, double m_lo, double m_hi);

}  // namespace occamview
