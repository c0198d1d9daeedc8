#include "occamview/selection/occamview_selector.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <map>

#include "occamview/core/error.h"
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

// At each end: the first-index argmax, ahead of the best of the others by a relative margin, and the
// same member at both ends. The score differences are linear in 1/M, so they keep their sign
// between the ends.
bool floorChoiceIsDecided(const std::vector<std::size_t>& floor, const std::vector<double>& geo_hat, const std::vector<double>& ac,
                          double lambda, double m_lo, double m_hi) {
  std::size_t winner = floor.size();
  for (const double m : {m_lo, m_hi}) {
    std::size_t w = floor.size();
    double ws = -1, second = -std::numeric_limits<double>::infinity();
    for (std::size_t k = 0; k < floor.size(); ++k) {
      const double score = geo_hat[floor[k]] + lambda * (ac[floor[k]] / m);
      if (score > ws) {
        if (w != floor.size()) second = std::max(second, ws);
        ws = score;
        w = k;
      } else {
        second = std::max(second, score);
      }
    }
    if (w == floor.size() || (winner != floor.size() && w != winner)) return false;
    if (!(ws - second > 1e-9 * (1.0 + std::abs(ws)))) return false;
    winner = w;
  }
  return true;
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

namespace {

// A proxy's voxel centres and outward directions as arrays, for the vectorised bound.
struct ProxyArrays {
  ProxyArrays() = default;
  explicit ProxyArrays(const ObjectProxy& p) {
    const std::size_t n = p.voxels.size();
    for (auto* v : {&cx, &cy, &cz, &nx, &ny, &nz}) v->resize(n);
    live.resize(n);
    for (std::size_t k = 0; k < n; ++k) {
      cx[k] = static_cast<float>(p.centers_W[k].x());
      cy[k] = static_cast<float>(p.centers_W[k].y());
      cz[k] = static_cast<float>(p.centers_W[k].z());
      nx[k] = static_cast<float>(p.normals_W[k].x());
      ny[k] = static_cast<float>(p.normals_W[k].y());
      nz[k] = static_cast<float>(p.normals_W[k].z());
      live[k] = p.normals_W[k].isZero() ? 0.0f : 1.0f;
    }
  }
  std::vector<float> cx, cy, cz, nx, ny, nz, live;
};

// The fast AC of eq. 9 (bound = false), or a cheap upper bound of it (bound = true): AC without
// the visibility indicator (no rays; vis ∈ {0, 1} only removes voxels), with a frustum test that
// accepts a superset of the exact one, so the bound is ≥ AC for every candidate.
std::vector<double> coverage(const std::vector<ObjectProxy>& proxies, const OccupancyGrid& grid,
                             const PinholeCamera& camera, std::span<const Candidate> candidates,
                             const OccamViewConfig& cfg, int num_threads, bool bound) {
  std::vector<double> ac(candidates.size(), 0.0);
  // Distinct camera centres, each with the candidates at it.
  std::map<std::array<float, 3>, std::vector<std::size_t>> at;
  for (std::size_t c = 0; c < candidates.size(); ++c) {
    const Vec3f t = candidates[c].T_W_C.translation();
    at[{t.x(), t.y(), t.z()}].push_back(c);
  }
  std::vector<const std::vector<std::size_t>*> groups;
  for (const auto& [k, v] : at) groups.push_back(&v);
  // Bound: the proxies as structures of arrays (live = 0 for the centroid's voxel).
  std::vector<ProxyArrays> soa(bound ? proxies.size() : 0);
  for (std::size_t j = 0; j < soa.size(); ++j) soa[j] = ProxyArrays(proxies[j]);
  const long ng = static_cast<long>(groups.size());
  const int threads = num_threads > 0 ? num_threads : 0;
#pragma omp parallel for schedule(dynamic, 1) num_threads(threads) if (threads != 1)
  for (long g = 0; g < ng; ++g) {
    const auto& members = *groups[static_cast<std::size_t>(g)];
    const Vec3d o = candidates[members.front()].T_W_C.translation().cast<double>();
    // Per voxel: the cheap tests first (the centroid's voxel, the outward side, the frustum of each
    // view at this position), the ray query only for voxels that some view would still credit.
    std::vector<Pose> T_C_W(members.size());
    for (std::size_t m = 0; m < members.size(); ++m) T_C_W[m] = candidates[members[m]].T_W_C.inverse();
    std::vector<long> counts(members.size());
    std::vector<double> sums(members.size(), 0.0);
    std::vector<std::uint8_t> in_view(members.size());
    std::vector<std::size_t> active;  // the views whose frustum can hold a voxel of this object
    std::vector<VoxelIndex> rays;       // exact: the voxels whose ray is needed
    std::vector<std::uint8_t> ray_views, vis;  // per ray: the active views that hold it; visible
    for (std::size_t j = 0; j < proxies.size(); ++j) {
      const auto& p = proxies[j];
      if (p.weight < cfg.tau_conf || p.voxels.empty()) continue;
      std::fill(counts.begin(), counts.end(), 0L);
      // Box of the proxy's voxel centres; a view is skipped when all 8 corners lie outside one of
      // its frustum planes (the frustum is convex, so it then holds none of the voxels).
      Vec3d bmin = p.centers_W.front(), bmax = bmin;
      for (const auto& c : p.centers_W) {
        bmin = bmin.cwiseMin(c);
        bmax = bmax.cwiseMax(c);
      }
      active.clear();
      const double ul = (-0.5 - camera.cx) / camera.fx, ur = (camera.width - 0.5 - camera.cx) / camera.fx;
      const double vt = (-0.5 - camera.cy) / camera.fy, vb = (camera.height - 0.5 - camera.cy) / camera.fy;
      for (std::size_t m = 0; m < members.size(); ++m) {
        int out_mask = 0x3F;
        for (int k = 0; k < 8; ++k) {
          const Vec3d corner(k & 1 ? bmax.x() : bmin.x(), k & 2 ? bmax.y() : bmin.y(), k & 4 ? bmax.z() : bmin.z());
          const Vec3d q = (T_C_W[m].cast<double>() * corner);
          int mask = 0;
          if (q.z() < cfg.near_m - 1e-4) mask |= 1;
          if (q.z() > cfg.far_m + 1e-4) mask |= 2;
          if (q.x() < ul * q.z() - 1e-4) mask |= 4;
          if (q.x() > ur * q.z() + 1e-4) mask |= 8;
          if (q.y() < vt * q.z() - 1e-4) mask |= 16;
          if (q.y() > vb * q.z() + 1e-4) mask |= 32;
          out_mask &= mask;
        }
        if (out_mask == 0) active.push_back(m);
      }
      if (active.empty()) continue;
      if (bound) {
        // One pass over the voxels (structure of arrays, no branch, eight float lanes): the outward
        // test and per view the frustum test, each on a margin far above its rounding — 1e-4 m² for
        // the outward product (float rounding of ~1e-6·|c − o|), 1e-4 in depth and in normalised
        // image coordinates (≈ 0.02 px) for the frustum, whose exact test is itself in float: the
        // grown tests accept every voxel the exact ones accept, so the count bounds the exact one
        // from above.
        const ProxyArrays& q = soa[j];
        const float e = 1e-4f;
        const float zn = static_cast<float>(cfg.near_m) - e, zf = static_cast<float>(cfg.far_m) + e;
        const float ul_e = static_cast<float>(ul) - e, ur_e = static_cast<float>(ur) + e;
        const float vt_e = static_cast<float>(vt) - e, vb_e = static_cast<float>(vb) + e;
        const std::size_t nv = q.cx.size();
        const float ox = static_cast<float>(o.x()), oy = static_cast<float>(o.y()), oz = static_cast<float>(o.z());
        const float wmin = cfg.outward ? -1e-4f : -std::numeric_limits<float>::infinity();  // off: all pass
        const float* cx = q.cx.data();
        const float* cy = q.cy.data();
        const float* cz = q.cz.data();
        const float* nx = q.nx.data();
        const float* ny = q.ny.data();
        const float* nz = q.nz.data();
        const float* live = q.live.data();
        for (std::size_t m : active) {
          const Eigen::Matrix3f R = candidates[members[m]].T_W_C.linear();  // columns: camera axes in W
          const float r0x = R(0, 0), r0y = R(1, 0), r0z = R(2, 0), r1x = R(0, 1), r1y = R(1, 1), r1z = R(2, 1);
          const float r2x = R(0, 2), r2y = R(1, 2), r2z = R(2, 2);
          int n = 0;
#pragma omp simd reduction(+ : n)
          for (std::size_t k = 0; k < nv; ++k) {
            const float dx = cx[k] - ox, dy = cy[k] - oy, dz = cz[k] - oz;
            const float w = -(dx * nx[k] + dy * ny[k] + dz * nz[k]);
            const float x = r0x * dx + r0y * dy + r0z * dz;
            const float y = r1x * dx + r1y * dy + r1z * dz;
            const float z = r2x * dx + r2y * dy + r2z * dz;
            n += (live[k] > 0) & (w > wmin) & (z >= zn) & (z <= zf) & (x >= ul_e * z - e) & (x <= ur_e * z + e) &
                 (y >= vt_e * z - e) & (y <= vb_e * z + e);
          }
          counts[m] = n;
        }
        for (std::size_t m = 0; m < members.size(); ++m) sums[m] += p.weight * static_cast<double>(counts[m]);
        continue;
      }
      // The cheap tests per voxel; the voxels some view would still credit, with those views,
      // then their rays in one batch (visibleFrom walks several at once).
      rays.clear();
      ray_views.clear();
      for (std::size_t k = 0; k < p.voxels.size(); ++k) {
        if (p.normals_W[k].isZero()) continue;
        if (cfg.outward && !((o - p.centers_W[k]).dot(p.normals_W[k]) > 0)) continue;
        bool any = false;
        for (std::size_t m : active) {
          in_view[m] = inFrustum(T_C_W[m], camera, p.centers_W[k], cfg);
          any |= in_view[m] != 0;
        }
        if (!any) continue;
        rays.push_back(p.voxels[k]);
        for (std::size_t m : active) ray_views.push_back(in_view[m]);
      }
      vis.assign(rays.size(), 1);
      if (cfg.occlusion) visibleFrom(grid, o, rays, vis.data());
      for (std::size_t r = 0; r < rays.size(); ++r) {
        if (!vis[r]) continue;
        for (std::size_t a = 0; a < active.size(); ++a) counts[active[a]] += ray_views[r * active.size() + a];
      }
      for (std::size_t m = 0; m < members.size(); ++m) sums[m] += p.weight * static_cast<double>(counts[m]);
    }
    for (std::size_t m = 0; m < members.size(); ++m) ac[members[m]] = sums[m];
  }
  return ac;
}

}  // namespace

std::vector<double> proxyCoverage(const std::vector<ObjectProxy>& proxies, const OccupancyGrid& grid,
                                  const PinholeCamera& camera, std::span<const Candidate> candidates,
                                  const OccamViewConfig& cfg, int num_threads) {
  return coverage(proxies, grid, camera, candidates, cfg, num_threads, false);
}

std::vector<double> proxyCoverageBound(const std::vector<ObjectProxy>& proxies, const OccupancyGrid& grid,
                                       const PinholeCamera& camera, std::span<const Candidate> candidates,
                                       const OccamViewConfig& cfg, int num_threads) {
  return coverage(proxies, grid, camera, candidates, cfg, num_threads, true);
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

Selection OccamViewSelector::select(const SelectionContext& ctx, std::span<const Candidate> candidates) {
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
  // The cache is keyed by a hash of the grid's states and of the memory, so a caller that changes
  // either (at the same frame index) gets fresh values.
  std::uint64_t h = 1469598103934665603ull;
  auto mix = [&h](std::uint64_t v) { h = (h ^ v) * 1099511628211ull; };
  const auto& raw = ctx.grid.raw();
  for (std::size_t i = 0; i + 8 <= raw.size(); i += 8) {
    std::uint64_t w;
    std::memcpy(&w, raw.data() + i, 8);
    mix(w);
  }
  for (std::size_t i = raw.size() / 8 * 8; i < raw.size(); ++i) mix(raw[i]);
  mix(static_cast<std::uint64_t>(ctx.grid.dims().x()) << 40 | static_cast<std::uint64_t>(ctx.grid.dims().y()) << 20 |
      static_cast<std::uint64_t>(ctx.grid.dims().z()));
  for (const auto& o : ctx.objects->objects()) {
    for (double v : {o.centroid_W.x(), o.centroid_W.y(), o.centroid_W.z(), o.extent_min_W.x(), o.extent_min_W.y(),
                     o.extent_min_W.z(), o.extent_max_W.x(), o.extent_max_W.y(), o.extent_max_W.z(), o.weight}) {
      std::uint64_t w;
      std::memcpy(&w, &v, 8);
      mix(w);
    }
  }
  const bool same_step = ctx.frame_index == cache_frame_ && h == cache_hash_;
  if (!same_step) {
    cache_proxies_ = &proxies_.extract(*ctx.objects, ctx.grid, config_.proxy);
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
  const double g_star = *std::max_element(geo_hat.begin(), geo_hat.end());  // eq. 11
  for (std::size_t i = 0; i < candidates.size(); ++i) {
    if (geo_hat[i] >= config_.tau * g_star) s.floor_set.push_back(i);  // eq. 12
  }

  // AC (eq. 9). Exact values come from proxyCoverage; the same count without the visibility
  // indicator is an upper bound (vis ∈ {0, 1}) that costs no ray. With division by the maximum,
  // the choice needs the exact AC on C_floor and the exact maximum over all candidates: walk the
  // positions of C_floor, then the other positions in decreasing order of their largest bound, a
  // fixed batch at a time (so the walked set does not depend on the thread count), until the
  // largest exact AC so far is at least the next bound — no unwalked candidate can exceed it.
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
    const std::vector<double> fresh = bound ? proxyCoverageBound(proxies, ctx.grid, ctx.camera, todo, config_, num_threads_)
                                            : proxyCoverage(proxies, ctx.grid, ctx.camera, todo, config_, num_threads_);
    for (std::size_t k = 0; k < where.size(); ++k) {
      out[where[k]] = fresh[k];
      cache[keyOf(todo[k].T_W_C)] = fresh[k];
    }
  };
  std::vector<std::size_t> all(candidates.size());
  for (std::size_t i = 0; i < all.size(); ++i) all[i] = i;
  std::vector<double> ac(candidates.size(), std::numeric_limits<double>::quiet_NaN());
  // Distinct positions, each with its candidates, in the order of first appearance.
  std::map<std::array<float, 3>, std::size_t> position_of;
  std::vector<std::vector<std::size_t>> at;
  for (std::size_t i = 0; i < candidates.size(); ++i) {
    const Vec3f t = candidates[i].T_W_C.translation();
    const auto [it, fresh] = position_of.try_emplace({t.x(), t.y(), t.z()}, at.size());
    if (fresh) at.emplace_back();
    at[it->second].push_back(i);
  }
  std::size_t walked = 0;
  double ac_max_hi = 0;  // > 0: the exact maximum was not needed; it lies in [ac_max, ac_max_hi]
  const bool prune = config_.prune && config_.occlusion && config_.normalisation == ScoreNormalisation::kMax;
  if (!prune) {
    scoreInto(ac, cache_ac_, false, all);
    walked = at.size();
  } else {
    // Upper bounds, all candidates (cheap: no ray, no per-voxel frustum test).
    std::vector<double> bound(candidates.size());
    scoreInto(bound, cache_bound_, true, all);
    std::vector<std::uint8_t> done(at.size(), 0);
    std::vector<std::size_t> batch;
    auto walk = [&](const std::vector<std::size_t>& positions) {
      std::vector<std::size_t> which;
      for (std::size_t p : positions) {
        done[p] = 1;
        which.insert(which.end(), at[p].begin(), at[p].end());
      }
      scoreInto(ac, cache_ac_, false, which);
      walked += positions.size();
    };
    for (std::size_t i : s.floor_set) {
      const std::size_t p = position_of.at({candidates[i].T_W_C.translation().x(), candidates[i].T_W_C.translation().y(),
                                            candidates[i].T_W_C.translation().z()});
      if (!done[p] && std::find(batch.begin(), batch.end(), p) == batch.end()) batch.push_back(p);
    }
    walk(batch);
    std::vector<std::pair<double, std::size_t>> order;  // (largest bound at the position, position)
    for (std::size_t p = 0; p < at.size(); ++p) {
      double b = 0;
      for (std::size_t i : at[p]) b = std::max(b, bound[i]);
      order.push_back({b, p});
    }
    std::stable_sort(order.begin(), order.end(), [](const auto& x, const auto& y) { return x.first > y.first; });
    constexpr std::size_t kBatch = 4;
    std::size_t next = 0;
    while (true) {
      double best = 0;
      for (double v : ac) best = std::isnan(v) ? best : std::max(best, v);
      while (next < order.size() && done[order[next].second]) ++next;
      if (next == order.size() || best >= order[next].first) break;
      // The maximum M is only bracketed, M ∈ [best, next bound]; every AC on C_floor is exact. Each
      // score of eq. 10 is linear in 1/M, so a candidate that beats every other floor member by a
      // margin at both ends of the bracket beats it everywhere inside: the choice (and, as best > 0,
      // the reason) is the one the exact M gives. The margin (1e-9, relative) keeps the floating-point
      // sums of the exhaustive selection on the same side.
      if (best > 0 && floorChoiceIsDecided(s.floor_set, geo_hat, ac, config_.lambda, best, order[next].first)) {
        ac_max_hi = order[next].first;
        break;
      }
      batch.clear();
      for (std::size_t k = next; k < order.size() && batch.size() < kBatch; ++k) {
        if (!done[order[k].second]) batch.push_back(order[k].second);
      }
      walk(batch);
    }
  }
  double ac_max = 0;
  for (double v : ac) ac_max = std::isnan(v) ? ac_max : std::max(ac_max, v);
  const double positions = static_cast<double>(at.size());
  if (ac_max == 0) {
    s.floor_set.clear();
    fallback("zero_coverage", n_objects, used, voxels);
    s.candidate_ac = ac;
    s.scores.push_back({"ac_positions", static_cast<double>(walked)});
    s.scores.push_back({"positions", positions});
    return s;
  }
  // AC^ (division by the maximum, or min–max over the full set when prune is off).
  std::vector<double> ac_hat(candidates.size(), std::numeric_limits<double>::quiet_NaN());
  if (config_.normalisation == ScoreNormalisation::kMax) {
    for (std::size_t i = 0; i < ac.size(); ++i) ac_hat[i] = ac[i] / ac_max;
  } else {
    ac_hat = normaliseScores(ac, config_.normalisation);
  }
  std::size_t best = geo_choice;
  const std::size_t floor_size = s.floor_set.size();
  double best_s = -1;
  for (std::size_t i : s.floor_set) {
    const double score = geo_hat[i] + config_.lambda * ac_hat[i];  // eq. 10
    if (score > best_s) {  // eq. 13; strict: ties keep the lowest index
      best_s = score;
      best = i;
    }
  }
  double best_ac_hat = ac_hat[best];
  if (ac_max_hi > 0) {
    // Decided without the exact maximum: the choice holds for every M in the bracket (above), the
    // normalised values of the winner are not known and are not reported.
    best_ac_hat = best_s = std::numeric_limits<double>::quiet_NaN();
  }
  s.candidate_ac = ac;
  s.index = best;
  s.reason = best == geo_choice ? SelectionReason::kGeometric : SelectionReason::kObjectCoverage;
  s.scores = {{"geo", candidates[best].geo_gain}, {"ac", ac[best]}, {"ac_hat", best_ac_hat}, {"s", best_s},
              {"floor_size", static_cast<double>(floor_size)}, {"geo_choice", static_cast<double>(geo_choice)},
              {"geo_choice_ac", ac[geo_choice]}, {"objects", n_objects}, {"objects_used", used}, {"proxy_voxels", voxels},
              {"ac_positions", static_cast<double>(walked)}, {"positions", positions}};
  if (ac_max_hi > 0) s.scores.push_back({"ac_max_upper", ac_max_hi});
  return s;
}

}  // namespace occamview
