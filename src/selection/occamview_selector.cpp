#include "occamview/selection/occamview_selector.h"

#include <algorithm>
#include <cstring>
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

std::vector<double> proxyCoverage(const std::vector<ObjectProxy>& proxies, const OccupancyGrid& grid,
                                  const PinholeCamera& camera, std::span<const Candidate> candidates,
                                  const OccamViewConfig& cfg, int num_threads) {
  std::vector<double> ac(candidates.size(), 0.0);
  // Distinct camera centres, each with the candidates at it.
  std::map<std::array<float, 3>, std::vector<std::size_t>> at;
  for (std::size_t c = 0; c < candidates.size(); ++c) {
    const Vec3f t = candidates[c].T_W_C.translation();
    at[{t.x(), t.y(), t.z()}].push_back(c);
  }
  std::vector<const std::vector<std::size_t>*> groups;
  for (const auto& [k, v] : at) groups.push_back(&v);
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
      for (std::size_t k = 0; k < p.voxels.size(); ++k) {
        if (p.normals_W[k].isZero()) continue;
        if (cfg.outward && !((o - p.centers_W[k]).dot(p.normals_W[k]) > 0)) continue;
        bool any = false;
        for (std::size_t m : active) {
          in_view[m] = inFrustum(T_C_W[m], camera, p.centers_W[k], cfg);
          any |= in_view[m] != 0;
        }
        if (!any) continue;
        if (cfg.occlusion && !isVisible(grid, o, p.voxels[k])) continue;
        for (std::size_t m : active) counts[m] += in_view[m];
      }
      for (std::size_t m = 0; m < members.size(); ++m) sums[m] += p.weight * static_cast<double>(counts[m]);
    }
    for (std::size_t m = 0; m < members.size(); ++m) ac[members[m]] = sums[m];
  }
  return ac;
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
    cache_proxies_ = extractProxies(*ctx.objects, ctx.grid, config_.proxy);
    cache_ac_.clear();
    cache_frame_ = ctx.frame_index;
    cache_hash_ = h;
  }
  const auto& proxies = cache_proxies_;
  double voxels = 0, used = 0;
  for (const auto& p : proxies) {
    if (p.weight < config_.tau_conf) continue;
    ++used;
    voxels += static_cast<double>(p.voxels.size());
  }
  const double n_objects = static_cast<double>(ctx.objects->objects().size());
  if (voxels == 0) return fallback("no_proxy_voxels", n_objects, used, voxels);
  std::vector<double> ac(candidates.size());
  {
    auto keyOf = [](const Pose& T) {
      std::array<float, 7> k;
      const Eigen::Quaternionf q(T.linear());
      k = {T.translation().x(), T.translation().y(), T.translation().z(), q.w(), q.x(), q.y(), q.z()};
      return k;
    };
    std::vector<Candidate> todo;
    std::vector<std::size_t> where;
    for (std::size_t i = 0; i < candidates.size(); ++i) {
      const auto it = cache_ac_.find(keyOf(candidates[i].T_W_C));
      if (it != cache_ac_.end()) {
        ac[i] = it->second;
      } else {
        todo.push_back(candidates[i]);
        where.push_back(i);
      }
    }
    const std::vector<double> fresh = proxyCoverage(proxies, ctx.grid, ctx.camera, todo, config_, num_threads_);
    for (std::size_t k = 0; k < where.size(); ++k) {
      ac[where[k]] = fresh[k];
      cache_ac_[keyOf(todo[k].T_W_C)] = fresh[k];
    }
  }
  if (std::all_of(ac.begin(), ac.end(), [](double v) { return v == 0; })) {
    fallback("zero_coverage", n_objects, used, voxels);
    s.candidate_ac = ac;
    return s;
  }
  std::vector<double> geo(candidates.size());
  for (std::size_t i = 0; i < geo.size(); ++i) geo[i] = candidates[i].geo_gain;
  const std::vector<double> geo_hat = normaliseScores(geo, config_.normalisation);
  const std::vector<double> ac_hat = normaliseScores(ac, config_.normalisation);
  const double g_star = *std::max_element(geo_hat.begin(), geo_hat.end());  // eq. 11
  std::size_t best = geo_choice, floor_size = 0;
  double best_s = -1;
  for (std::size_t i = 0; i < candidates.size(); ++i) {
    if (!(geo_hat[i] >= config_.tau * g_star)) continue;  // eq. 12
    ++floor_size;
    s.floor_set.push_back(i);
    const double score = geo_hat[i] + config_.lambda * ac_hat[i];  // eq. 10
    if (score > best_s) {  // eq. 13; strict: ties keep the lowest index
      best_s = score;
      best = i;
    }
  }
  s.candidate_ac = ac;
  s.index = best;
  s.reason = best == geo_choice ? SelectionReason::kGeometric : SelectionReason::kObjectCoverage;
  s.scores = {{"geo", candidates[best].geo_gain}, {"ac", ac[best]}, {"ac_hat", ac_hat[best]}, {"s", best_s},
              {"floor_size", static_cast<double>(floor_size)}, {"geo_choice", static_cast<double>(geo_choice)},
              {"geo_choice_ac", ac[geo_choice]}, {"objects", n_objects}, {"objects_used", used}, {"proxy_voxels", voxels}};
  return s;
}

}  // namespace occamview
