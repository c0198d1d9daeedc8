#include "occamview/selection/proxy_coverage.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>

#include "occamview/core/aabb.h"
#include "occamview/core/simd.h"
#include "occamview/occupancy/ray_query.h"
#include "proxy_walk.h"

namespace occamview {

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

namespace detail {

namespace {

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

}  // namespace

PositionWalk::PositionWalk(const StepProxies& sp, const OccupancyGrid& grid, const PinholeCamera& camera,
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
        const Vec3d corner = boxCorner(q.bmin, q.bmax, k);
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
  for (std::size_t s = 0; s < kStride; ++s)
    for (std::size_t i = s; i < item_.size(); i += kStride) order_.push_back(static_cast<std::uint32_t>(i));
}

/// Walks the next n items (all of them: n = SIZE_MAX).
void PositionWalk::advance(std::size_t n) {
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

double PositionWalk::sum(std::size_t m, bool upper) const {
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
long PositionWalk::grownTests(const ProxyArrays& q, std::size_t m, double ul, double ur, double vt, double vb,
                              std::uint8_t* out) const {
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
  const Eigen::Matrix3f R = T_C_W_[m].linear().transpose();                  // columns: camera axes in W
  for (int a = 0; a < 3; ++a)
    for (int b = 0; b < 3; ++b) f.r[3 * a + b] = R(b, a);  // row a of the rotation W → C
  return simdLevel() == SimdLevel::kAvx512 ? grownAvx512(q, f, out) : grownAvx2(q, f, out);
}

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

std::vector<long> creditByProxy(const StepProxies& sp, const OccupancyGrid& grid, const PinholeCamera& camera,
                                const Candidate& view, const OccamViewConfig& cfg) {
  std::vector<long> out(sp.proxies.size(), 0);
  if (sp.proxies.empty()) return out;
  PositionWalk w(sp, grid, camera, std::span<const Candidate>(&view, 1), {0}, cfg, true);
  w.advance(std::numeric_limits<std::size_t>::max());
  for (std::size_t j = 0; j < out.size(); ++j) out[j] = w.credited(0, j);
  return out;
}

}  // namespace detail

std::vector<double> proxyCoverage(const std::vector<ObjectProxy>& proxies, const OccupancyGrid& grid, const PinholeCamera& camera,
                                  std::span<const Candidate> candidates, const OccamViewConfig& cfg, int num_threads) {
  return detail::coverage(detail::StepProxies(proxies, cfg), grid, camera, candidates, cfg, num_threads, false);
}

std::vector<double> proxyCoverageBound(const std::vector<ObjectProxy>& proxies, const OccupancyGrid& grid,
                                       const PinholeCamera& camera, std::span<const Candidate> candidates,
                                       const OccamViewConfig& cfg, int num_threads) {
  return detail::coverage(detail::StepProxies(proxies, cfg), grid, camera, candidates, cfg, num_threads, true);
}

}  // namespace occamview
