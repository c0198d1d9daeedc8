#pragma once
// Inside the proxy coverage of eq. 9 (proxy_coverage.cpp), shared with the selector's pruning
// (occamview_selector.cpp): the proxies of one planning step as arrays, and the walk from one
// camera position that brackets each view's AC while it goes.

#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include "occamview/selection/occamview_config.h"
#include "occamview/selection/view_selector.h"

namespace occamview::detail {

// What every position's walk of one step shares: the proxies that count (w_j ≥ τ_conf, not
// empty), each as arrays for the vectorised grown tests, with the box of its voxel centres.
struct ProxyArrays {
  ProxyArrays() = default;
  explicit ProxyArrays(const ObjectProxy& p) {
    const std::size_t n = p.voxels.size();
    for (auto* v : {&cx, &cy, &cz, &nx, &ny, &nz}) v->resize(n);
    live.resize(n);
    bmin = bmax = p.centers_W.front();
    for (std::size_t k = 0; k < n; ++k) {
      cx[k] = static_cast<float>(p.centers_W[k].x());
      cy[k] = static_cast<float>(p.centers_W[k].y());
      cz[k] = static_cast<float>(p.centers_W[k].z());
      nx[k] = static_cast<float>(p.normals_W[k].x());
      ny[k] = static_cast<float>(p.normals_W[k].y());
      nz[k] = static_cast<float>(p.normals_W[k].z());
      live[k] = p.normals_W[k].isZero() ? 0.0f : 1.0f;  // the centroid's voxel earns nothing
      bmin = bmin.cwiseMin(p.centers_W[k]);
      bmax = bmax.cwiseMax(p.centers_W[k]);
    }
  }
  std::vector<float> cx, cy, cz, nx, ny, nz, live;
  Vec3d bmin, bmax;
};

// The proxies of one step that count, as ProxyArrays (the selector caches one per step).
struct StepProxies {
  StepProxies(const std::vector<ObjectProxy>& all, const OccamViewConfig& cfg) : StepProxies(all, cfg, nullptr, {}) {}
  /// The same, taking the arrays of a proxy equal to one of the previous step's (previous[i]: its
  /// index there, ProxyExtractor::previousIndex) from `before` instead of converting it again.
  StepProxies(const std::vector<ObjectProxy>& all, const OccamViewConfig& cfg, StepProxies* before,
              std::span<const std::int64_t> previous) {
    slot_of.assign(all.size(), -1);
    for (std::size_t i = 0; i < all.size(); ++i) {
      const ObjectProxy& p = all[i];
      if (p.weight < cfg.tau_conf || p.voxels.empty()) continue;
      slot_of[i] = static_cast<std::int64_t>(arrays.size());
      proxies.push_back(&p);
      const std::int64_t was = i < previous.size() ? previous[i] : -1;
      const std::int64_t slot = before && was >= 0 && static_cast<std::size_t>(was) < before->slot_of.size()
                                    ? before->slot_of[static_cast<std::size_t>(was)]
                                    : -1;
      if (slot >= 0) {
        arrays.push_back(std::move(before->arrays[static_cast<std::size_t>(slot)]));
      } else {
        arrays.emplace_back(p);
      }
    }
  }
  std::vector<const ObjectProxy*> proxies;
  std::vector<ProxyArrays> arrays;
  std::vector<std::int64_t> slot_of;  // per proxy of `all`: its index in arrays, or −1
};

// The walk of eq. 9 from one camera position, for the views there (`members`), in pieces.
//
// Per proxy, the views whose frustum can hold one of its voxels (box test), then per voxel and
// view a grown test (outward side and frustum on margins far above their rounding, float SIMD)
// that accepts whatever the exact tests accept: the voxels some view may credit are the items.
// An item costs the exact tests and, where a view still credits it, a ray (visibleFrom). Items are
// taken in a strided order (every 16th, then the next 16th, ...) so that a partial walk has seen
// a spread of every object; after any piece each view's AC is bracketed by [lo, hi]: lo counts
// the credited items so far, hi adds the items still to walk that the grown tests accept. The
// bound before any item (hi) is the ray-free upper bound; after the last item lo = hi = AC, the
// sums in the same order (proxy by proxy) as the exhaustive count, so the same number.
class PositionWalk {
 public:
  /// The walk for the views `members` of `candidates` (one camera centre). items = false: only
  /// the ray-free bound (hi) is wanted; nothing can be walked.
  PositionWalk(const StepProxies& sp, const OccupancyGrid& grid, const PinholeCamera& camera,
               std::span<const Candidate> candidates, std::vector<std::size_t> members, const OccamViewConfig& cfg, bool items);

  const std::vector<std::size_t>& members() const { return members_; }
  bool done() const { return next_ == order_.size(); }
  std::size_t items() const { return order_.size(); }
  std::size_t itemsWalked() const { return next_; }

  /// Walks the next n items (all of them: n = SIZE_MAX).
  void advance(std::size_t n);

  /// Bracket of member m's AC: Σ_j w_j·credited (lo) and Σ_j w_j·(credited + grown − taken) (hi),
  /// proxy by proxy; lo = hi = AC once done.
  double lo(std::size_t m) const { return sum(m, false); }
  double hi(std::size_t m) const { return sum(m, true); }
  /// Voxels of proxy j (an index of StepProxies::proxies) that member m credits so far.
  long credited(std::size_t m, std::size_t j) const { return credited_[m * sp_.proxies.size() + j]; }

  /// Items are walked in this stride (every 16th, then the next 16th, …): a partial walk has
  /// seen a spread of every object.
  static constexpr std::size_t kStride = 16;

 private:
  struct Item {
    std::uint32_t proxy, voxel, flags;  // flags: offset of its per-active-view grown bits
  };

  double sum(std::size_t m, bool upper) const;
  long grownTests(const ProxyArrays& q, std::size_t m, double ul, double ur, double vt, double vb, std::uint8_t* out) const;

  const StepProxies& sp_;
  const OccupancyGrid& grid_;
  const PinholeCamera& camera_;
  const OccamViewConfig& cfg_;
  std::vector<std::size_t> members_;
  Vec3d o_;
  std::vector<Pose> T_C_W_;
  std::vector<std::vector<std::uint32_t>> active_;  // per proxy: the views its box may meet
  std::vector<long> grown_, credited_, taken_;      // [member × proxy]
  std::vector<Item> item_;
  std::vector<std::uint8_t> flags_;
  std::vector<std::uint32_t> order_;
  std::size_t next_ = 0;
  // Scratch of advance().
  std::vector<VoxelIndex> rays_;
  std::vector<std::array<std::uint32_t, 2>> ray_item_;  // (item, offset of its views in views_)
  std::vector<std::uint8_t> views_, vis_;
};

/// The candidates grouped by camera centre, in order of first appearance.
std::vector<std::vector<std::size_t>> byPosition(std::span<const Candidate> candidates);
/// Whole walks (exact AC, bound = false) or none (the ray-free bound) at every position.
std::vector<double> coverage(const StepProxies& sp, const OccupancyGrid& grid, const PinholeCamera& camera,
                             std::span<const Candidate> candidates, const OccamViewConfig& cfg, int num_threads, bool bound);

/// The voxels `view` credits, per proxy of sp.proxies (a whole walk; Σ_j w_j·voxels_j is its AC).
std::vector<long> creditByProxy(const StepProxies& sp, const OccupancyGrid& grid, const PinholeCamera& camera,
                                const Candidate& view, const OccamViewConfig& cfg);

}  // namespace occamview::detail
