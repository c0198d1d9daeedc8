#include "occamview/selection/occamview_selector.h"
#include "occamview/selection/selector_registry.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <limits>
#include <map>
#include <memory>
#include <optional>
#include <span>
#include <type_traits>

#include "occamview/core/error.h"
#include "occamview/core/simd.h"
#include "occamview/occupancy/ray_query.h"

namespace occamview {

void OccamViewConfig::validate() const {
  if (!(tau >= 0 && tau <= 1)) throw ConfigError("occamview.tau: " + std::to_string(tau) + " is not in [0, 1]");
  if (!(lambda >= 0)) throw ConfigError("occamview.lambda: " + std::to_string(lambda) + " is not >= 0");
  if (!(near_m > 0 && far_m > near_m)) throw ConfigError("occamview.near_m/far_m: need 0 < near < far");
  if (!(proxy.h_min_m > 0 && proxy.h_max_m >= proxy.h_min_m && proxy.padding_m >= 0)) {
    throw ConfigError("occamview.proxy: need padding_m >= 0 and 0 < h_min_m <= h_max_m");
  }
}

namespace {

// Indicators of eq. 9 that depend on the camera centre only.
bool passesCentreTests(const OccupancyGrid& grid, const Vec3d& o, const ObjectProxy& p, std::size_t k,
                       const OccamViewConfig& cfg) {
  if (p.normals_W[k].isZero()) return false;  // the voxel holding the centroid never earns credit
  // ⟨(o − v)/|o − v|, n_v⟩ > 0 ⇔ (o − v)·n_v > 0.
  if (cfg.outward && !((o - p.centers_W[k]).dot(p.normals_W[k]) > 0)) return false;
  return !cfg.occlusion || isVisible(grid, o, p.voxels[k]);
}

bool inFrustum(const Pose& T_C_W, const PinholeCamera& cam, const Vec3d& v, const OccamViewConfig& cfg) {
  const Vec3f p = T_C_W * v.cast<float>();
  if (!(p.z() >= cfg.near_m && p.z() <= cfg.far_m)) return false;
  const Vec2f uv = cam.project(p);
  return uv.x() >= -0.5f && uv.x() < cam.width - 0.5f && uv.y() >= -0.5f && uv.y() < cam.height - 0.5f;
}

}  // namespace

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
    if (!(ws - second > 1e-9 * (1.0 + std::abs(ws)))) return kNone;
    winner = w;
  }
  return floor[winner];
}

bool floorChoiceIsDecided(const std::vector<std::size_t>& floor, const std::vector<double>& geo_hat, const std::vector<double>& ac,
                          double lambda, double m_lo, double m_hi) {
  return floorWinner(floor, geo_hat, ac, ac, lambda, m_lo, m_hi) != std::numeric_limits<std::size_t>::max();
}

std::vector<double> proxyCoverageReference(const std::vector<ObjectProxy>& proxies, const OccupancyGrid& grid,
                                           const PinholeCamera& camera, std::span<const Candidate> candidates,
                                           const OccamViewConfig& cfg) {
  std::vector<double> ac(candidates.size(), 0.0);
  for (std::size_t c = 0; c < candidates.size(); ++c) {
    const Pose T_C_W = candidates[c].T_W_C.inverse();
    const Vec3d o = candidates[c].T_W_C.translation().cast<double>();
    double sum = 0;
    for (const auto& p : proxies) {
      if (p.weight < cfg.tau_conf) continue;
      long count = 0;
      for (std::size_t k = 0; k < p.voxels.size(); ++k) {
        if (inFrustum(T_C_W, camera, p.centers_W[k], cfg) && passesCentreTests(grid, o, p, k, cfg)) ++count;
      }
      sum += p.weight * static_cast<double>(count);
    }
    ac[c] = sum;
  }
  return ac;
}

namespace detail {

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

}  // namespace detail

namespace {

using detail::ProxyArrays;
using detail::StepProxies;

// The grown tests of one view on one proxy's voxels (PositionWalk::grownTests): its margins,
// camera centre and rotation (rows: the camera axes in W).
struct GrownFrame {
  float e = 1e-4f;
  float zn, zf, ul_e, ur_e, vt_e, vb_e, ox, oy, oz, wmin;
  float r[9];
};

// One loop body for both uses; the count-only one (the bound at every position) stores nothing.
template <bool kStore>
[[gnu::always_inline]] inline int grownKernel(const ProxyArrays& q, const GrownFrame& f, std::uint8_t* out) {
  const float e = f.e, zn = f.zn, zf = f.zf, ul_e = f.ul_e, ur_e = f.ur_e, vt_e = f.vt_e, vb_e = f.vb_e;
  const float ox = f.ox, oy = f.oy, oz = f.oz, wmin = f.wmin;
  const float r0x = f.r[0], r0y = f.r[1], r0z = f.r[2], r1x = f.r[3], r1y = f.r[4], r1z = f.r[5];
  const float r2x = f.r[6], r2y = f.r[7], r2z = f.r[8];
  const float *cx = q.cx.data(), *cy = q.cy.data(), *cz = q.cz.data();
  const float *nx = q.nx.data(), *ny = q.ny.data(), *nz = q.nz.data(), *live = q.live.data();
  const std::size_t nv = q.cx.size();
  int n = 0;
#pragma omp simd reduction(+ : n)
  for (std::size_t k = 0; k < nv; ++k) {
    const float dx = cx[k] - ox, dy = cy[k] - oy, dz = cz[k] - oz;
    const float w = -(dx * nx[k] + dy * ny[k] + dz * nz[k]);
    const float x = r0x * dx + r0y * dy + r0z * dz;
    const float y = r1x * dx + r1y * dy + r1z * dz;
    const float z = r2x * dx + r2y * dy + r2z * dz;
    const int in = (live[k] > 0) & (w > wmin) & (z >= zn) & (z <= zf) & (x >= ul_e * z - e) & (x <= ur_e * z + e) &
                   (y >= vt_e * z - e) & (y <= vb_e * z + e);
    if constexpr (kStore) out[k] = static_cast<std::uint8_t>(in);
    n += in;
  }
  return n;
}

// The kernel in eight float lanes (AVX2) and in sixteen (AVX-512, where simdLevel() has it). The
// tests are margins (the exact ones decide), so the two may differ only in which voxels within
// float rounding of a grown plane they let through.
int grownAvx2(const ProxyArrays& q, const GrownFrame& f, std::uint8_t* out) {
  return out ? grownKernel<true>(q, f, out) : grownKernel<false>(q, f, out);
}
OCCAMVIEW_TARGET_AVX512 int grownAvx512(const ProxyArrays& q, const GrownFrame& f, std::uint8_t* out) {
  return out ? grownKernel<true>(q, f, out) : grownKernel<false>(q, f, out);
}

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
  PositionWalk(const StepProxies& sp, const OccupancyGrid& grid, const PinholeCamera& camera,
               std::span<const Candidate> candidates, std::vector<std::size_t> members, const OccamViewConfig& cfg,
               bool items)
      : sp_(sp), grid_(grid), camera_(camera), cfg_(cfg), members_(std::move(members)) {
    const std::size_t nm = members_.size(), np = sp.proxies.size();
    o_ = candidates[members_.front()].T_W_C.translation().cast<double>();
    T_C_W_.resize(nm);
    for (std::size_t m = 0; m < nm; ++m) T_C_W_[m] = candidates[members_[m]].T_W_C.inverse();
    grown_.assign(nm * np, 0);
    credited_.assign(nm * np, 0);
    taken_.assign(nm * np, 0);
    active_.resize(np);
    std::vector<std::uint8_t> mask, any;
    const double ul = (-0.5 - camera.cx) / camera.fx, ur = (camera.width - 0.5 - camera.cx) / camera.fx;
    const double vt = (-0.5 - camera.cy) / camera.fy, vb = (camera.height - 0.5 - camera.cy) / camera.fy;
    for (std::size_t j = 0; j < np; ++j) {
      const ProxyArrays& q = sp.arrays[j];
      // No voxel of the proxy visible from here (an occupied layer across the way, e.g. a wall
      // between two rooms): no view credits any, so there is nothing to walk.
      if (cfg.occlusion && hiddenBehindOccupiedLayer(grid, o_, q.bmin, q.bmax)) continue;
      // A view is skipped when all 8 corners of the box lie outside one of its frustum planes
      // (the frustum is convex, so it then holds none of the voxels).
      for (std::size_t m = 0; m < nm; ++m) {
        int out_mask = 0x3F;
        for (int k = 0; k < 8; ++k) {
          const Vec3d corner(k & 1 ? q.bmax.x() : q.bmin.x(), k & 2 ? q.bmax.y() : q.bmin.y(), k & 4 ? q.bmax.z() : q.bmin.z());
          const Vec3d c = (T_C_W_[m].cast<double>() * corner);
          int bits = 0;
          if (c.z() < cfg.near_m - 1e-4) bits |= 1;
          if (c.z() > cfg.far_m + 1e-4) bits |= 2;
          if (c.x() < ul * c.z() - 1e-4) bits |= 4;
          if (c.x() > ur * c.z() + 1e-4) bits |= 8;
          if (c.y() < vt * c.z() - 1e-4) bits |= 16;
          if (c.y() > vb * c.z() + 1e-4) bits |= 32;
          out_mask &= bits;
        }
        if (out_mask == 0) active_[j].push_back(static_cast<std::uint32_t>(m));
      }
      const std::size_t nv = q.cx.size(), na = active_[j].size();
      if (na == 0) continue;
      mask.assign(nv * na, 0);
      for (std::size_t a = 0; a < na; ++a) {
        const std::size_t m = active_[j][a];
        grown_[m * np + j] = grownTests(q, m, ul, ur, vt, vb, items ? mask.data() + a * nv : nullptr);
      }
      if (!items) continue;
      any.assign(nv, 0);
      for (std::size_t a = 0; a < na; ++a) {
        const std::uint8_t* ma = mask.data() + a * nv;
        std::uint8_t* an = any.data();
#pragma omp simd
        for (std::size_t k = 0; k < nv; ++k) an[k] |= ma[k];
      }
      for (std::size_t k = 0; k < nv; ++k) {
        if (!any[k]) continue;
        item_.push_back({static_cast<std::uint32_t>(j), static_cast<std::uint32_t>(k), static_cast<std::uint32_t>(flags_.size())});
        for (std::size_t a = 0; a < na; ++a) flags_.push_back(mask[a * nv + k]);
      }
    }
    constexpr std::size_t kStride = 16;
    for (std::size_t s = 0; s < kStride; ++s)
      for (std::size_t i = s; i < item_.size(); i += kStride) order_.push_back(static_cast<std::uint32_t>(i));
  }

  const std::vector<std::size_t>& members() const { return members_; }
  bool done() const { return next_ == order_.size(); }
  std::size_t items() const { return order_.size(); }
  std::size_t itemsWalked() const { return next_; }

  /// Walks the next n items (all of them: n = SIZE_MAX).
  void advance(std::size_t n) {
    const std::size_t np = sp_.proxies.size();
    const std::size_t end = next_ + std::min(n, order_.size() - next_);
    rays_.clear();
    ray_item_.clear();
    views_.clear();
    for (std::size_t r = next_; r < end; ++r) {
      const Item& it = item_[order_[r]];
      const ObjectProxy& p = *sp_.proxies[it.proxy];
      const auto& act = active_[it.proxy];
      const std::uint8_t* fl = flags_.data() + it.flags;
      for (std::size_t a = 0; a < act.size(); ++a) taken_[act[a] * np + it.proxy] += fl[a];
      // ⟨(o − v)/|o − v|, n_v⟩ > 0 ⇔ (o − v)·n_v > 0, then the frustum of each view the grown
      // test let through; the ray only for a voxel some view still credits.
      if (cfg_.outward && !((o_ - p.centers_W[it.voxel]).dot(p.normals_W[it.voxel]) > 0)) continue;
      bool any = false;
      const std::size_t v0 = views_.size();
      for (std::size_t a = 0; a < act.size(); ++a) {
        const std::uint8_t in = fl[a] && inFrustum(T_C_W_[act[a]], camera_, p.centers_W[it.voxel], cfg_);
        views_.push_back(in);
        any |= in != 0;
      }
      if (!any) {
        views_.resize(v0);
        continue;
      }
      rays_.push_back(p.voxels[it.voxel]);
      ray_item_.push_back({order_[r], static_cast<std::uint32_t>(v0)});
    }
    vis_.assign(rays_.size(), 1);
    if (cfg_.occlusion) visibleFrom(grid_, o_, rays_, vis_.data());
    for (std::size_t r = 0; r < rays_.size(); ++r) {
      if (!vis_[r]) continue;
      const Item& it = item_[ray_item_[r][0]];
      const auto& act = active_[it.proxy];
      for (std::size_t a = 0; a < act.size(); ++a) credited_[act[a] * np + it.proxy] += views_[ray_item_[r][1] + a];
    }
    next_ = end;
  }

  /// Bracket of member m's AC: Σ_j w_j·credited (lo) and Σ_j w_j·(credited + grown − taken) (hi),
  /// proxy by proxy; lo = hi = AC once done.
  double lo(std::size_t m) const { return sum(m, false); }
  double hi(std::size_t m) const { return sum(m, true); }

 private:
  struct Item {
    std::uint32_t proxy, voxel, flags;  // flags: offset of its per-active-view grown bits
  };

  double sum(std::size_t m, bool upper) const {
    const std::size_t np = sp_.proxies.size();
    double s = 0;
    for (std::size_t j = 0; j < np; ++j) {
      const long n = credited_[m * np + j] + (upper ? grown_[m * np + j] - taken_[m * np + j] : 0);
      s += sp_.proxies[j]->weight * static_cast<double>(n);
    }
    return s;
  }

  // The grown tests of eq. 9's indicators for view m on the voxels of proxy j, eight float lanes:
  // the outward test on a margin of 1e-4 m² (float rounding ~1e-6·|c − o|), the frustum on 1e-4 in
  // depth and in normalised image coordinates (≈ 0.02 px; the exact test is itself in float).
  // Writes 1/0 per voxel to out (when not null); returns the count.
  long grownTests(const ProxyArrays& q, std::size_t m, double ul, double ur, double vt, double vb, std::uint8_t* out) const {
    GrownFrame f;
    const float e = f.e;
    f.zn = static_cast<float>(cfg_.near_m) - e;
    f.zf = static_cast<float>(cfg_.far_m) + e;
    f.ul_e = static_cast<float>(ul) - e;
    f.ur_e = static_cast<float>(ur) + e;
    f.vt_e = static_cast<float>(vt) - e;
    f.vb_e = static_cast<float>(vb) + e;
    f.ox = static_cast<float>(o_.x());
    f.oy = static_cast<float>(o_.y());
    f.oz = static_cast<float>(o_.z());
    f.wmin = cfg_.outward ? -1e-4f : -std::numeric_limits<float>::infinity();  // off: all pass
    const Eigen::Matrix3f R = T_C_W_[m].linear().transpose();  // columns: camera axes in W
    for (int a = 0; a < 3; ++a)
      for (int b = 0; b < 3; ++b) f.r[3 * a + b] = R(b, a);  // row a of the rotation W → C
    return simdLevel() == SimdLevel::kAvx512 ? grownAvx512(q, f, out) : grownAvx2(q, f, out);
  }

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

// The candidates grouped by camera centre, in order of first appearance.
std::vector<std::vector<std::size_t>> byPosition(std::span<const Candidate> candidates) {
  std::map<std::array<float, 3>, std::size_t> index;
  std::vector<std::vector<std::size_t>> at;
  for (std::size_t i = 0; i < candidates.size(); ++i) {
    const Vec3f t = candidates[i].T_W_C.translation();
    const auto [it, fresh] = index.try_emplace({t.x(), t.y(), t.z()}, at.size());
    if (fresh) at.emplace_back();
    at[it->second].push_back(i);
  }
  return at;
}

// Whole walks (exact AC) or none (the ray-free bound) at every position.
std::vector<double> coverage(const StepProxies& sp, const OccupancyGrid& grid, const PinholeCamera& camera,
                             std::span<const Candidate> candidates, const OccamViewConfig& cfg, int num_threads, bool bound) {
  std::vector<double> ac(candidates.size(), 0.0);
  if (sp.proxies.empty()) return ac;
  const auto at = byPosition(candidates);
  const long ng = static_cast<long>(at.size());
  const int threads = num_threads > 0 ? num_threads : 0;
#pragma omp parallel for schedule(dynamic, 1) num_threads(threads) if (threads != 1)
  for (long g = 0; g < ng; ++g) {
    PositionWalk w(sp, grid, camera, candidates, at[static_cast<std::size_t>(g)], cfg, !bound);
    if (!bound) w.advance(std::numeric_limits<std::size_t>::max());
    for (std::size_t m = 0; m < w.members().size(); ++m) ac[w.members()[m]] = bound ? w.hi(m) : w.lo(m);
  }
  return ac;
}

}  // namespace

std::vector<double> proxyCoverage(const std::vector<ObjectProxy>& proxies, const OccupancyGrid& grid,
                                  const PinholeCamera& camera, std::span<const Candidate> candidates,
                                  const OccamViewConfig& cfg, int num_threads) {
  return coverage(StepProxies(proxies, cfg), grid, camera, candidates, cfg, num_threads, false);
}

std::vector<double> proxyCoverageBound(const std::vector<ObjectProxy>& proxies, const OccupancyGrid& grid,
                                       const PinholeCamera& camera, std::span<const Candidate> candidates,
                                       const OccamViewConfig& cfg, int num_threads) {
  return coverage(StepProxies(proxies, cfg), grid, camera, candidates, cfg, num_threads, true);
}

std::vector<std::size_t> geoFloor(const std::vector<double>& geo_hat, double tau) {
  const double g_star = *std::max_element(geo_hat.begin(), geo_hat.end());  // eq. 11
  std::vector<std::size_t> floor;
  for (std::size_t i = 0; i < geo_hat.size(); ++i)
    if (geo_hat[i] >= tau * g_star) floor.push_back(i);  // eq. 12
  return floor;
}

std::vector<double> normaliseScores(const std::vector<double>& x, ScoreNormalisation mode) {
  std::vector<double> out(x.size(), 0.0);
  if (x.empty()) return out;
  const auto [mn, mx] = std::minmax_element(x.begin(), x.end());
  for (std::size_t i = 0; i < x.size(); ++i) {
    if (mode == ScoreNormalisation::kMax) out[i] = *mx > 0 ? x[i] / *mx : 0.0;
    else out[i] = *mx > *mn ? (x[i] - *mn) / (*mx - *mn) : 0.0;
  }
  return out;
}

OccamViewSelector::OccamViewSelector(OccamViewConfig config, int num_threads) : config_(config), num_threads_(num_threads) {
  config_.validate();
}

OccamViewSelector::~OccamViewSelector() = default;

namespace {

// Adds the wall time of its scope to *slot (when slot is not null).
class ScopeTimer {
 public:
  explicit ScopeTimer(double* slot) : slot_(slot), t0_(std::chrono::steady_clock::now()) {}
  ~ScopeTimer() {
    if (slot_) *slot_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0_).count();
  }
  ScopeTimer(const ScopeTimer&) = delete;
  ScopeTimer& operator=(const ScopeTimer&) = delete;

 private:
  double* slot_;
  std::chrono::steady_clock::time_point t0_;
};

}  // namespace

Selection OccamViewSelector::select(const SelectionContext& ctx, std::span<const Candidate> candidates) {
  auto slot = [this](double SelectionProfile::*field) { return profile_ ? &(profile_->*field) : nullptr; };
  if (profile_) ++profile_->calls;
  const ScopeTimer total(slot(&SelectionProfile::total_s));
  Selection s;
  const std::size_t geo_choice = argmaxGeoGain(candidates);
  auto fallback = [&](const char* why, double objects, double used, double voxels) {
    s.index = geo_choice;
    s.reason = SelectionReason::kFallback;
    s.note = why;
    s.scores = {{"geo", candidates[geo_choice].geo_gain}, {"geo_choice", static_cast<double>(geo_choice)},
                {"objects", objects}, {"objects_used", used}, {"proxy_voxels", voxels}};
    return s;
  };
  if (!ctx.objects || ctx.objects->empty()) return fallback("memory_empty", 0, 0, 0);
  // Within one planning step (same frame index, grid and memory) a reselection after an
  // unreachable target reuses the proxies and the AC of the candidates already scored.
  // The cache is keyed by the grid's revision stamp and a hash of the memory, so a caller that
  // changes either (at the same frame index) gets fresh values.
  std::optional<ScopeTimer> hash_timer(std::in_place, slot(&SelectionProfile::hash_s));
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
  hash_timer.reset();
  const bool same_step = ctx.frame_index == cache_frame_ && h == cache_hash_;
  if (!same_step) {
    const ScopeTimer t(slot(&SelectionProfile::proxies_s));
    cache_proxies_ = &proxies_.extract(*ctx.objects, ctx.grid, config_.proxy);
    // (Arrays of proxies equal to last step's are taken over; the selection is unchanged.)
    auto arrays = std::make_unique<detail::StepProxies>(*cache_proxies_, config_, cache_arrays_.get(), proxies_.previousIndex());
    cache_arrays_ = std::move(arrays);
    cache_ac_.clear();
    cache_bound_.clear();
    cache_frame_ = ctx.frame_index;
    cache_hash_ = h;
  }
  const auto& proxies = *cache_proxies_;
  double voxels = 0, used = 0;
  for (const auto& p : proxies) {
    if (p.weight < config_.tau_conf) continue;
    ++used;
    voxels += static_cast<double>(p.voxels.size());
  }
  const double n_objects = static_cast<double>(ctx.objects->objects().size());
  if (voxels == 0) return fallback("no_proxy_voxels", n_objects, used, voxels);
  // IG^_geo and the floor (eq. 11–12) do not depend on AC.
  std::vector<double> geo(candidates.size());
  for (std::size_t i = 0; i < geo.size(); ++i) geo[i] = candidates[i].geo_gain;
  const std::vector<double> geo_hat = normaliseScores(geo, config_.normalisation);
  s.floor_set = geoFloor(geo_hat, config_.tau);

  // AC (eq. 9): whole walks give the exact value; the same count without the visibility indicator
  // (vis ∈ {0, 1}) is an upper bound that costs no ray. With division by the maximum the pruned
  // path below walks only as far as the choice needs.
  auto keyOf = [](const Pose& T) {
    const Eigen::Quaternionf q(T.linear());
    return std::array<float, 7>{T.translation().x(), T.translation().y(), T.translation().z(), q.w(), q.x(), q.y(), q.z()};
  };
  // Exact AC (bound = false) or its upper bound (true) for the candidates `which`, through a cache
  // keyed by pose.
  auto scoreInto = [&](std::vector<double>& out, std::map<std::array<float, 7>, double>& cache, bool bound,
                       const std::vector<std::size_t>& which) {
    std::vector<Candidate> todo;
    std::vector<std::size_t> where;
    for (std::size_t i : which) {
      const auto it = cache.find(keyOf(candidates[i].T_W_C));
      if (it != cache.end()) {
        out[i] = it->second;
      } else {
        todo.push_back(candidates[i]);
        where.push_back(i);
      }
    }
    if (todo.empty()) return;
    const ScopeTimer t(slot(bound ? &SelectionProfile::bounds_s : &SelectionProfile::exact_s));
    const std::vector<double> fresh = coverage(*cache_arrays_, ctx.grid, ctx.camera, todo, config_, num_threads_, bound);
    for (std::size_t k = 0; k < where.size(); ++k) {
      out[where[k]] = fresh[k];
      cache[keyOf(todo[k].T_W_C)] = fresh[k];
    }
  };
  std::vector<std::size_t> all(candidates.size());
  for (std::size_t i = 0; i < all.size(); ++i) all[i] = i;
  std::vector<double> ac(candidates.size(), std::numeric_limits<double>::quiet_NaN());
  const std::vector<std::vector<std::size_t>> at = byPosition(candidates);
  std::size_t walked = 0;
  double ac_max_hi = 0;  // > 0: the exact maximum was not needed; it lies in [ac_max, ac_max_hi]
  std::size_t decided = std::numeric_limits<std::size_t>::max();  // the winner, when decided on brackets
  double decided_m = 0;  // there: the maximum's lower end
  double items = 0, items_walked = 0;  // pruned: the voxels the walks started hold, and walked
  const bool prune = config_.prune && config_.occlusion && config_.normalisation == ScoreNormalisation::kMax;
  if (!prune) {
    scoreInto(ac, cache_ac_, false, all);
    walked = at.size();
  } else {
    // Every candidate's AC bracketed, [lo, hi]: [0, ray-free bound] at first, [AC, AC] where this
    // step's cache has it. Each round walks a piece (a 16th of its items) at each position that
    // can still matter — those of C_floor members not known exactly, and the one holding the
    // largest upper bound (it bounds the maximum M) — until one floor member wins eq. 13 for
    // every AC in the brackets and every M in [max lo, max hi] (floorWinner), or the floor and
    // the maximum are exact. Rounds and pieces do not depend on the thread count.
    std::vector<double> lo(candidates.size(), 0.0), hi(candidates.size());
    scoreInto(hi, cache_bound_, true, all);
    std::vector<std::uint8_t> exact(candidates.size(), 0);
    for (std::size_t i = 0; i < candidates.size(); ++i) {
      const auto it = cache_ac_.find(keyOf(candidates[i].T_W_C));
      if (it == cache_ac_.end()) continue;
      ac[i] = lo[i] = hi[i] = it->second;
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
        std::fill(ac.begin(), ac.end(), 0.0);
        break;
      }
      if (m_lo > 0) {
        decided = floorWinner(s.floor_set, geo_hat, lo, hi, config_.lambda, m_lo, m_hi);
        if (decided != std::numeric_limits<std::size_t>::max()) {
          if (m_lo < m_hi) ac_max_hi = m_hi;
          decided_m = m_lo;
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
        std::size_t w = s.floor_set.front();
        for (std::size_t i : s.floor_set) w = pessimistic(i) > pessimistic(w) ? i : w;
        const double ws = pessimistic(w);
        bool contested = false;
        for (std::size_t i : s.floor_set) {
          if (i == w) continue;
          const bool reaches = m > 0 ? geo_hat[i] + config_.lambda * (hi[i] / m) >= ws - 1e-9 * (1.0 + std::abs(ws))
                                     : hi[i] > 0 || geo_hat[i] >= ws - 1e-9 * (1.0 + std::abs(ws));
          if (!reaches) continue;
          contested = true;
          want(i);
        }
        if (contested) want(w);
      }
      want(arg_hi);
      if (round.empty()) {
        for (std::size_t i : s.floor_set) want(i);
      }
      if (round.empty()) break;  // C_floor and the maximum are exact: score them below
      const long nr = static_cast<long>(round.size());
      const int threads = num_threads_ > 0 ? num_threads_ : 0;
#pragma omp parallel for schedule(dynamic, 1) num_threads(threads) if (threads != 1 && nr > 1)
      for (long r = 0; r < nr; ++r) {
        const std::size_t p = round[static_cast<std::size_t>(r)];
        if (!walks[p]) walks[p] = std::make_unique<PositionWalk>(sp, ctx.grid, ctx.camera, candidates, at[p], config_, true);
        walks[p]->advance(std::max<std::size_t>(64, (walks[p]->items() + 15) / 16));
      }
      for (std::size_t p : round) {
        const PositionWalk& w = *walks[p];
        for (std::size_t m = 0; m < w.members().size(); ++m) {
          const std::size_t i = w.members()[m];
          if (exact[i]) continue;
          lo[i] = w.lo(m);
          hi[i] = w.hi(m);
          if (w.done()) {
            ac[i] = lo[i];
            exact[i] = 1;
            cache_ac_[keyOf(candidates[i].T_W_C)] = ac[i];
          }
        }
      }
    }
    for (const auto& w : walks) {
      if (!w) continue;
      ++walked;
      items += static_cast<double>(w->items());
      items_walked += static_cast<double>(w->itemsWalked());
    }
  }
  double ac_max = 0;
  for (double v : ac) ac_max = std::isnan(v) ? ac_max : std::max(ac_max, v);
  const double positions = static_cast<double>(at.size());
  const bool on_brackets = decided != std::numeric_limits<std::size_t>::max();
  if (!on_brackets && ac_max == 0) {  // (decided on brackets means max lo > 0)
    s.floor_set.clear();
    fallback("zero_coverage", n_objects, used, voxels);
    s.candidate_ac = ac;
    s.scores.push_back({"ac_positions", static_cast<double>(walked)});
    s.scores.push_back({"positions", positions});
    return s;
  }
  const std::size_t floor_size = s.floor_set.size();
  std::size_t best = geo_choice;
  double best_s = -1, best_ac_hat = std::numeric_limits<double>::quiet_NaN();
  if (on_brackets) {
    // The winner for every AC in the brackets and every M in [max lo, max hi]; its normalised
    // values are reported only where its AC and M are both exact.
    best = decided;
    if (!std::isnan(ac[best]) && ac_max_hi == 0 && ac_max == decided_m) {
      best_ac_hat = ac[best] / ac_max;
      best_s = geo_hat[best] + config_.lambda * best_ac_hat;
    } else {
      best_s = std::numeric_limits<double>::quiet_NaN();
    }
  } else {
    // C_floor and M exact (or every AC, without pruning). AC^: division by the maximum, or min–max
    // over the full set when prune is off.
    std::vector<double> ac_hat(candidates.size(), std::numeric_limits<double>::quiet_NaN());
    if (config_.normalisation == ScoreNormalisation::kMax) {
      for (std::size_t i = 0; i < ac.size(); ++i) ac_hat[i] = ac[i] / ac_max;
    } else {
      ac_hat = normaliseScores(ac, config_.normalisation);
    }
    for (std::size_t i : s.floor_set) {
      const double score = geo_hat[i] + config_.lambda * ac_hat[i];  // eq. 10
      if (score > best_s) {  // eq. 13; strict: ties keep the lowest index
        best_s = score;
        best = i;
      }
    }
    best_ac_hat = ac_hat[best];
  }
  s.candidate_ac = ac;
  s.index = best;
  s.reason = best == geo_choice ? SelectionReason::kGeometric : SelectionReason::kObjectCoverage;
  s.scores = {{"geo", candidates[best].geo_gain}, {"ac", ac[best]}, {"ac_hat", best_ac_hat}, {"s", best_s},
              {"floor_size", static_cast<double>(floor_size)}, {"geo_choice", static_cast<double>(geo_choice)},
              {"geo_choice_ac", ac[geo_choice]}, {"objects", n_objects}, {"objects_used", used}, {"proxy_voxels", voxels},
              {"ac_positions", static_cast<double>(walked)}, {"positions", positions}};
  if (ac_max_hi > 0) s.scores.push_back({"ac_max_upper", ac_max_hi});
  if (prune) {
    s.scores.push_back({"ac_items", items});
    s.scores.push_back({"ac_items_walked", items_walked});
  }
  return s;
}

}  // namespace occamview

namespace occamview {

std::unique_ptr<ViewSelector> makeOccamViewSelector(const SelectorSetup& setup);
std::unique_ptr<ViewSelector> makeOccamViewSelector(const SelectorSetup& setup) {
  return std::make_unique<OccamViewSelector>(setup.occamview, setup.num_threads);
}

}  // namespace occamview
