// The OccamView selector: select() below is eq. 10–15 over the pieces of floor_rule.h (the floor
// and its winner) and proxy_coverage.cpp (AC of eq. 9); what it adds is the per-step cache and the
// pruning that walks AC only as far as the choice needs.

#include "occamview/selection/occamview_selector.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <map>
#include <memory>
#include <optional>
#include <span>

#include "occamview/core/error.h"
#include "occamview/core/scope_timer.h"
#include "occamview/selection/selector_registry.h"
#include "proxy_walk.h"

namespace occamview {

using detail::PositionWalk;
using detail::StepProxies;

namespace {

constexpr std::size_t kNone = std::numeric_limits<std::size_t>::max();
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
/// A pruning round walks a 16th of a position's items (PositionWalk::kStride), at least this many.
constexpr std::size_t kMinPieceItems = 64;

OccamViewSelector::PoseKey poseKey(const Pose& T) {
  const Eigen::Quaternionf q(T.linear());
  return {T.translation().x(), T.translation().y(), T.translation().z(), q.w(), q.x(), q.y(), q.z()};
}

// FNV-1a over the grid's revision and every object's box and weight: the per-step cache's key.
std::uint64_t stepHash(const SelectionContext& ctx) {
  std::uint64_t h = 1469598103934665603ull;
  auto mix = [&h](std::uint64_t v) { h = (h ^ v) * 1099511628211ull; };
  mix(ctx.grid.revision());
  for (const auto& o : ctx.objects->objects()) {
    for (double v : {o.centroid_W.x(), o.centroid_W.y(), o.centroid_W.z(), o.extent_min_W.x(), o.extent_min_W.y(),
                     o.extent_min_W.z(), o.extent_max_W.x(), o.extent_max_W.y(), o.extent_max_W.z(), o.weight}) {
      std::uint64_t w;
      std::memcpy(&w, &v, 8);
      mix(w);
    }
  }
  return h;
}

// A_t of eq. 9: the objects with w_j ≥ τ_conf, and the proxy voxels they hold.
struct ProxyTally {
  double objects = 0, used = 0, voxels = 0;
};

// eq. 15: the geometric choice where the objects give nothing to compare by.
Selection fallbackSelection(std::span<const Candidate> candidates, std::size_t geo_choice, const ProxyTally& tally,
                            const char* why) {
  Selection s;
  s.index = geo_choice;
  s.reason = SelectionReason::kFallback;
  s.note = why;
  s.scores = {{"geo", candidates[geo_choice].geo_gain},
              {"geo_choice", static_cast<double>(geo_choice)},
              {"objects", tally.objects},
              {"objects_used", tally.used},
              {"proxy_voxels", tally.voxels}};
  return s;
}

}  // namespace

void OccamViewConfig::validate() const {
  if (!(tau >= 0 && tau <= 1)) throw ConfigError("occamview.tau: " + std::to_string(tau) + " is not in [0, 1]");
  if (!(lambda >= 0)) throw ConfigError("occamview.lambda: " + std::to_string(lambda) + " is not >= 0");
  if (!(near_m > 0 && far_m > near_m)) throw ConfigError("occamview.near_m/far_m: need 0 < near < far");
  if (!(proxy.h_min_m > 0 && proxy.h_max_m >= proxy.h_min_m && proxy.padding_m >= 0)) {
    throw ConfigError("occamview.proxy: need padding_m >= 0 and 0 < h_min_m <= h_max_m");
  }
}

struct OccamViewSelector::Coverage {
  std::vector<double> ac;              ///< exact AC; NaN where pruning showed it cannot matter
  std::size_t positions = 0;           ///< distinct camera centres among the candidates
  std::size_t walked = 0;              ///< positions whose walk started
  double ac_max_hi = 0;                ///< > 0: the exact maximum was not needed; it lies in [max AC, ac_max_hi]
  std::size_t decided = kNone;         ///< the winner, when decided on brackets (then max lo > 0)
  double decided_m = 0;                ///< there: the maximum's lower end
  double items = 0, items_walked = 0;  ///< pruned: the voxels the started walks hold, and walked
  bool pruned = false;
};

OccamViewSelector::OccamViewSelector(OccamViewConfig config, int num_threads) : config_(config), num_threads_(num_threads) {
  config_.validate();
}

OccamViewSelector::~OccamViewSelector() = default;

void OccamViewSelector::refreshStep(const SelectionContext& ctx) {
  std::optional<ScopeTimer> hash_timer(std::in_place, slot(&SelectionProfile::hash_s));
  const std::uint64_t h = stepHash(ctx);
  hash_timer.reset();
  if (ctx.frame_index == cache_frame_ && h == cache_hash_) return;
  const ScopeTimer t(slot(&SelectionProfile::proxies_s));
  cache_proxies_ = &proxies_.extract(*ctx.objects, ctx.grid, config_.proxy);
  // (Arrays of proxies equal to last step's are taken over; the selection is unchanged.)
  auto arrays = std::make_unique<StepProxies>(*cache_proxies_, config_, cache_arrays_.get(), proxies_.previousIndex());
  cache_arrays_ = std::move(arrays);
  cache_ac_.clear();
  cache_bound_.clear();
  cache_frame_ = ctx.frame_index;
  cache_hash_ = h;
}

void OccamViewSelector::scoreInto(const SelectionContext& ctx, std::span<const Candidate> candidates, std::vector<double>& out,
                                  std::map<PoseKey, double>& cache, bool bound, const std::vector<std::size_t>& which) {
  std::vector<Candidate> todo;
  std::vector<std::size_t> where;
  for (std::size_t i : which) {
    const auto it = cache.find(poseKey(candidates[i].T_W_C));
    if (it != cache.end()) {
      out[i] = it->second;
    } else {
      todo.push_back(candidates[i]);
      where.push_back(i);
    }
  }
  if (todo.empty()) return;
  const ScopeTimer t(slot(bound ? &SelectionProfile::bounds_s : &SelectionProfile::exact_s));
  const std::vector<double> fresh = detail::coverage(*cache_arrays_, ctx.grid, ctx.camera, todo, config_, num_threads_, bound);
  for (std::size_t k = 0; k < where.size(); ++k) {
    out[where[k]] = fresh[k];
    cache[poseKey(todo[k].T_W_C)] = fresh[k];
  }
}

OccamViewSelector::Coverage OccamViewSelector::exactCoverage(const SelectionContext& ctx, std::span<const Candidate> candidates) {
  Coverage c;
  c.ac.assign(candidates.size(), kNaN);
  std::vector<std::size_t> all(candidates.size());
  for (std::size_t i = 0; i < all.size(); ++i) all[i] = i;
  scoreInto(ctx, candidates, c.ac, cache_ac_, false, all);
  c.positions = c.walked = detail::byPosition(candidates).size();
  return c;
}

// Why this is longer than 80 lines: one loop whose state (the brackets, the walks, the round)
// is shared by every part; split up, each part would take all of it as arguments.
//
// Every candidate's AC bracketed, [lo, hi]: [0, ray-free bound] at first, [AC, AC] where this
// step's cache has it. Each round walks a piece (a 16th of its items) at each position that can
// still matter — those of C_floor members not known exactly, and the one holding the largest upper
// bound (it bounds the maximum M) — until one floor member wins eq. 13 for every AC in the brackets
// and every M in [max lo, max hi] (floorWinner), or the floor and the maximum are exact. Rounds and
// pieces do not depend on the thread count.
OccamViewSelector::Coverage OccamViewSelector::prunedCoverage(const SelectionContext& ctx, std::span<const Candidate> candidates,
                                                              const std::vector<double>& geo_hat) {
  const std::vector<std::size_t>& floor = diag_.floor_set;
  Coverage c;
  c.pruned = true;
  c.ac.assign(candidates.size(), kNaN);
  const std::vector<std::vector<std::size_t>> at = detail::byPosition(candidates);
  c.positions = at.size();
  std::vector<std::size_t> all(candidates.size());
  for (std::size_t i = 0; i < all.size(); ++i) all[i] = i;
  std::vector<double> lo(candidates.size(), 0.0), hi(candidates.size());
  scoreInto(ctx, candidates, hi, cache_bound_, true, all);
  std::vector<std::uint8_t> exact(candidates.size(), 0);
  for (std::size_t i = 0; i < candidates.size(); ++i) {
    const auto it = cache_ac_.find(poseKey(candidates[i].T_W_C));
    if (it == cache_ac_.end()) continue;
    c.ac[i] = lo[i] = hi[i] = it->second;
    exact[i] = 1;
  }
  std::vector<std::size_t> position_of(candidates.size());
  for (std::size_t p = 0; p < at.size(); ++p)
    for (std::size_t i : at[p]) position_of[i] = p;
  const ScopeTimer t(slot(&SelectionProfile::exact_s));
  const StepProxies& sp = *cache_arrays_;
  std::vector<std::unique_ptr<PositionWalk>> walks(at.size());
  std::vector<std::size_t> round;
  while (true) {
    double m_lo = 0, m_hi = 0;
    std::size_t arg_hi = candidates.size();
    for (std::size_t i = 0; i < candidates.size(); ++i) {
      m_lo = std::max(m_lo, lo[i]);
      if (hi[i] > m_hi) {
        m_hi = hi[i];
        arg_hi = i;
      }
    }
    if (m_hi == 0) {  // 0 ≤ AC ≤ hi = 0 everywhere
      std::fill(c.ac.begin(), c.ac.end(), 0.0);
      break;
    }
    if (m_lo > 0) {
      c.decided = floorWinner(floor, geo_hat, lo, hi, config_.lambda, m_lo, m_hi);
      if (c.decided != kNone) {
        if (m_lo < m_hi) c.ac_max_hi = m_hi;
        c.decided_m = m_lo;
        break;
      }
    }
    round.clear();
    auto want = [&](std::size_t i) {
      if (!exact[i] && std::find(round.begin(), round.end(), position_of[i]) == round.end()) round.push_back(position_of[i]);
    };
    // Only the walks that can move the decision: at each end of M's bracket, the leader (best
    // pessimistic score) and the floor members whose optimistic score reaches it, when there is
    // one; and the largest upper bound (it bounds M, and a first credited voxel gives max lo > 0).
    // A floor of one member needs nothing but max lo > 0: its own walk is skipped. Where these
    // are exact and the choice is still open, every floor member's walk (the rule before).
    for (const double m : {m_lo, m_hi}) {
      auto pessimistic = [&](std::size_t i) { return geo_hat[i] + (m > 0 ? config_.lambda * (lo[i] / m) : 0.0); };
      std::size_t w = floor.front();
      for (std::size_t i : floor) w = pessimistic(i) > pessimistic(w) ? i : w;
      const double ws = pessimistic(w);
      const double margin = kFloorWinMargin * (1.0 + std::abs(ws));
      bool contested = false;
      for (std::size_t i : floor) {
        if (i == w) continue;
        const bool reaches =
            m > 0 ? geo_hat[i] + config_.lambda * (hi[i] / m) >= ws - margin : hi[i] > 0 || geo_hat[i] >= ws - margin;
        if (!reaches) continue;
        contested = true;
        want(i);
      }
      if (contested) want(w);
    }
    want(arg_hi);
    if (round.empty()) {
      for (std::size_t i : floor) want(i);
    }
    if (round.empty()) break;  // C_floor and the maximum are exact: score them below
    const long nr = static_cast<long>(round.size());
    const int threads = num_threads_ > 0 ? num_threads_ : 0;
#pragma omp parallel for schedule(dynamic, 1) num_threads(threads) if (threads != 1 && nr > 1)
    for (long r = 0; r < nr; ++r) {
      const std::size_t p = round[static_cast<std::size_t>(r)];
      if (!walks[p]) walks[p] = std::make_unique<PositionWalk>(sp, ctx.grid, ctx.camera, candidates, at[p], config_, true);
      walks[p]->advance(
          std::max<std::size_t>(kMinPieceItems, (walks[p]->items() + PositionWalk::kStride - 1) / PositionWalk::kStride));
    }
    for (std::size_t p : round) {
      const PositionWalk& w = *walks[p];
      for (std::size_t m = 0; m < w.members().size(); ++m) {
        const std::size_t i = w.members()[m];
        if (exact[i]) continue;
        lo[i] = w.lo(m);
        hi[i] = w.hi(m);
        if (w.done()) {
          c.ac[i] = lo[i];
          exact[i] = 1;
          cache_ac_[poseKey(candidates[i].T_W_C)] = c.ac[i];
        }
      }
    }
  }
  for (const auto& w : walks) {
    if (!w) continue;
    ++c.walked;
    c.items += static_cast<double>(w->items());
    c.items_walked += static_cast<double>(w->itemsWalked());
  }
  return c;
}

// The chosen view's AC by object (one more whole walk, from the chosen view alone), for the
// planning log: which objects' proxies a choice was made for.
void OccamViewSelector::creditChosen(const SelectionContext& ctx, const Candidate& chosen) {
  const ScopeTimer t(slot(&SelectionProfile::exact_s));
  const StepProxies& sp = *cache_arrays_;
  const std::vector<long> voxels = detail::creditByProxy(sp, ctx.grid, ctx.camera, chosen, config_);
  for (std::size_t j = 0; j < voxels.size(); ++j) {
    if (voxels[j] == 0) continue;
    const ObjectProxy& p = *sp.proxies[j];
    diag_.chosen_credit.push_back({static_cast<std::size_t>(p.object), voxels[j], p.weight * static_cast<double>(voxels[j])});
  }
}

struct OccamViewSelector::FloorChoice {
  std::size_t best;
  double s = kNaN, ac_hat = kNaN;  ///< its s (eq. 10) and AC^, NaN where not known exactly
};

OccamViewSelector::FloorChoice OccamViewSelector::chooseOnFloor(const Coverage& cov, const std::vector<double>& geo_hat,
                                                                double ac_max) const {
  const std::vector<double>& ac = cov.ac;
  FloorChoice f{cov.decided};
  if (cov.decided != kNone) {
    // The winner for every AC in the brackets and every M in [max lo, max hi]; its normalised
    // values are reported only where its AC and M are both exact.
    if (!std::isnan(ac[f.best]) && cov.ac_max_hi == 0 && ac_max == cov.decided_m) {
      f.ac_hat = ac[f.best] / ac_max;
      f.s = geo_hat[f.best] + config_.lambda * f.ac_hat;
    }
    return f;
  }
  // C_floor and M exact (or every AC, without pruning). AC^: division by the maximum, or min–max
  // over the full set when prune is off.
  std::vector<double> ac_hat(geo_hat.size(), kNaN);
  if (config_.normalisation == ScoreNormalisation::kMax) {
    for (std::size_t i = 0; i < ac.size(); ++i) ac_hat[i] = ac[i] / ac_max;
  } else {
    ac_hat = normaliseScores(ac, config_.normalisation);
  }
  f.best = floorArgmax(diag_.floor_set, geo_hat, ac_hat, config_.lambda, &f.s);
  f.ac_hat = ac_hat[f.best];
  return f;
}

Selection OccamViewSelector::select(const SelectionContext& ctx, std::span<const Candidate> candidates) {
  if (profile_) ++profile_->calls;
  const ScopeTimer total(slot(&SelectionProfile::total_s));
  diag_ = {};
  const std::size_t geo_choice = argmaxGeoGain(candidates);
  ProxyTally tally;
  if (!ctx.objects || ctx.objects->empty()) return fallbackSelection(candidates, geo_choice, tally, "memory_empty");

  // Proxies U_j (eq. 6–8) of the objects A_t with w_j ≥ τ_conf.
  refreshStep(ctx);
  for (const auto& p : *cache_proxies_) {
    if (p.weight < config_.tau_conf) continue;
    ++tally.used;
    tally.voxels += static_cast<double>(p.voxels.size());
  }
  tally.objects = static_cast<double>(ctx.objects->objects().size());
  if (tally.voxels == 0) return fallbackSelection(candidates, geo_choice, tally, "no_proxy_voxels");

  // IG^_geo and the floor (eq. 11–12) do not depend on AC.
  std::vector<double> geo(candidates.size());
  for (std::size_t i = 0; i < geo.size(); ++i) geo[i] = candidates[i].geo_gain;
  const std::vector<double> geo_hat = normaliseScores(geo, config_.normalisation);
  diag_.floor_set = geoFloor(geo_hat, config_.tau);

  // AC (eq. 9): exact at every candidate, or (division by the maximum) walked only as far as the
  // choice on C_floor needs.
  const bool prune = config_.prune && config_.occlusion && config_.normalisation == ScoreNormalisation::kMax;
  const Coverage cov = prune ? prunedCoverage(ctx, candidates, geo_hat) : exactCoverage(ctx, candidates);
  const std::vector<double>& ac = cov.ac;
  diag_.candidate_ac = ac;
  double ac_max = 0;
  for (double v : ac) ac_max = std::isnan(v) ? ac_max : std::max(ac_max, v);
  if (cov.decided == kNone && ac_max == 0) {  // eq. 15: no candidate sees a proxy voxel
    diag_.floor_set.clear();
    Selection s = fallbackSelection(candidates, geo_choice, tally, "zero_coverage");
    s.scores.push_back({"ac_positions", static_cast<double>(cov.walked)});
    s.scores.push_back({"positions", static_cast<double>(cov.positions)});
    return s;
  }

  // eq. 10 and 13 on C_floor.
  const FloorChoice f = chooseOnFloor(cov, geo_hat, ac_max);
  Selection s;
  s.index = f.best;
  s.reason = f.best == geo_choice ? SelectionReason::kGeometric : SelectionReason::kObjectCoverage;
  s.scores = {{"geo", candidates[f.best].geo_gain},
              {"ac", ac[f.best]},
              {"ac_hat", f.ac_hat},
              {"s", f.s},
              {"floor_size", static_cast<double>(diag_.floor_set.size())},
              {"geo_choice", static_cast<double>(geo_choice)},
              {"geo_choice_ac", ac[geo_choice]},
              {"objects", tally.objects},
              {"objects_used", tally.used},
              {"proxy_voxels", tally.voxels},
              {"ac_positions", static_cast<double>(cov.walked)},
              {"positions", static_cast<double>(cov.positions)}};
  if (cov.ac_max_hi > 0) s.scores.push_back({"ac_max_upper", cov.ac_max_hi});
  if (cov.pruned) {
    s.scores.push_back({"ac_items", cov.items});
    s.scores.push_back({"ac_items_walked", cov.items_walked});
  }
  creditChosen(ctx, candidates[f.best]);
  return s;
}

std::unique_ptr<ViewSelector> makeOccamViewSelector(const SelectorSetup& setup);
std::unique_ptr<ViewSelector> makeOccamViewSelector(const SelectorSetup& setup) {
  return std::make_unique<OccamViewSelector>(setup.occamview, setup.num_threads);
}

}  // namespace occamview
