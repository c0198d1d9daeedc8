// The rasteriser's coverage stage: which pixels of a view no Gaussian contributes to (what IG_geo
// counts), for many views from one position at a time.
#include "occamview/core/error.h"
#include "occamview/splat/rasterizer.h"
#include "raster_binning.h"
#include "raster_tile.h"

namespace occamview {

using namespace raster;

namespace {

// A Gaussian reduced to what the coverage test needs.
template <typename T>
struct CoverGaussian {
  T mx, my, a, b, c;
  T min_power;  ///< contributes where power ≥ ln(alpha_min / opacity): no exp in the test
  T ey;         ///< half height of that ellipse, rowReachOfLog(C, −min_power)
  std::int32_t rect[4];
};

// The working arrays of coverageViews (kept per thread between calls).
template <typename T>
struct CoverScratch {
  std::vector<T> d, soa;
  std::vector<CoverGaussian<T>> vis;
  std::vector<std::uint8_t> maybe;
  std::vector<std::int32_t> keep, rects;  // int32, not bytes: a byte store in a float loop blocks vectorisation
  std::vector<std::uint32_t> cand, offsets, ids;
};

// open[k] = 1 for pixels of the tile no Gaussian of the list contributes to; stops when none is
// left open. Each Gaussian is tested on the tile rows its contributing ellipse reaches (|y − my| ≤
// ey): outside them power < min_power, so skipping them changes nothing.
template <typename T>
[[gnu::always_inline]] inline void coverTile(const CoverGaussian<T>* vis, const std::uint32_t* ids, std::size_t count, int x0,
                                             int y0, int nx, int ny, T* open) {
  alignas(64) T X[kTileSize];
  T remaining = 0;
  for (int k = 0; k < kTileSize; ++k) X[k] = static_cast<T>(x0 + k);
  for (int k = 0; k < kRow; ++k) {
    open[k] = inTile(k, nx, ny) ? T(1) : T(0);
    remaining += open[k];
  }
  for (std::size_t e = 0; e < count && remaining > T(0); ++e) {
    const CoverGaussian<T>& v = vis[ids[e]];
    const T mx = v.mx, my = v.my, a = v.a, b = v.b, c = v.c, pmin = v.min_power;
    int k0, k1;
    if (!reachRows(my, v.ey, y0, ny, k0, k1)) continue;
    for (int row = k0 / kTileSize; row < k1 / kTileSize; ++row) {
      const T dy = static_cast<T>(y0 + row) - my;
      T* o = open + row * kTileSize;
      T closed = 0;
#pragma omp simd reduction(+ : closed)
      for (int k = 0; k < kTileSize; ++k) {
        const T dx = X[k] - mx;
        const T power = T(-0.5) * (a * dx * dx + c * dy * dy) - b * dx * dy;
        // min(amax, o·e^power) ≥ amin ⟺ power ≥ ln(amin / o), as amax ≥ amin.
        const bool hit = power >= pmin;  // (a power above 0, from rounding, used as it is)
        closed += hit ? o[k] : T(0);
        o[k] = hit ? T(0) : o[k];
      }
      remaining -= closed;
    }
  }
}

void coverTileF2(const CoverGaussian<float>* vis, const std::uint32_t* ids, std::size_t count, int x0, int y0, int nx, int ny,
                 float* open) {
  coverTile<float>(vis, ids, count, x0, y0, nx, ny, open);
}
OCCAMVIEW_TARGET_AVX512 void coverTileF512(const CoverGaussian<float>* vis, const std::uint32_t* ids, std::size_t count, int x0,
                                           int y0, int nx, int ny, float* open) {
  coverTile<float>(vis, ids, count, x0, y0, nx, ny, open);
}

template <typename T>
void coverTileAny(const CoverGaussian<T>* vis, const std::uint32_t* ids, std::size_t count, int x0, int y0, int nx, int ny,
                  T* open) {
  if constexpr (std::is_same_v<T, float>) {
    if (simdLevel() == SimdLevel::kAvx512)
      coverTileF512(vis, ids, count, x0, y0, nx, ny, open);
    else
      coverTileF2(vis, ids, count, x0, y0, nx, ny, open);
  } else
    coverTile<T>(vis, ids, count, x0, y0, nx, ny, open);
}

}  // namespace

// Coverage: a compact projection (only Gaussians whose footprint reaches the image are kept),
// tiles binned without sorting (order does not matter for "any contributor"), and the whole-tile
// vector loop of the forward pass reduced to a covered mask that stops once every pixel is covered.
template <typename T>
std::vector<std::uint8_t> Rasterizer<T>::coverage(const GaussianParams<T>& g, const PinholeCamera& camera,
                                                  const Pose& T_W_C) const {
  return std::move(coverageViews(g, camera, {T_W_C}, nullptr).front());
}

template <typename T>
CoverageCache<T> Rasterizer<T>::prepareCoverage(const GaussianParams<T>& g) const {
  const T amin = static_cast<T>(config_.alpha_min), amax = static_cast<T>(config_.alpha_max);
  CoverageCache<T> c;
  c.smax.resize(g.n);
  c.min_power.resize(g.n);
  const int sd = g.scale_dims;
  // In lanes: the projection's exp (expClamped: the same scale and opacity as the forward pass)
  // and logPos (a few ulps against libm).
  const T* lsc = g.log_scales;
  const T* logit = g.opacity_logits;
  T* smax = c.smax.data();
  T* pmin = c.min_power.data();
  const std::size_t n = g.n;
  if (sd == 1) {
#pragma omp simd
    for (std::size_t i = 0; i < n; ++i) smax[i] = expClamped(lsc[i]);
  } else {
#pragma omp simd
    for (std::size_t i = 0; i < n; ++i) {
      const T ls = std::max(std::max(lsc[3 * i], lsc[3 * i + 1]), lsc[3 * i + 2]);
      smax[i] = expClamped(ls);
    }
  }
  // alpha_min = 0: every Gaussian contributes everywhere its power is <= 0.
  if (!(amin > T(0))) {
    std::fill(c.min_power.begin(), c.min_power.end(), -std::numeric_limits<T>::infinity());
    return c;
  }
  const T log_amin = std::log(amin);
#pragma omp simd
  for (std::size_t i = 0; i < n; ++i) {
    // o = 1 / (1 + e^-x), and ln(amin / o) = ln amin + ln(1 + e^-x).
    const T onep = T(1) + expClamped(-logit[i]);
    const T o = T(1) / onep;
    const bool use = (o < amax ? o : amax) >= amin;
    pmin[i] = use ? log_amin + logPos(onep) : std::numeric_limits<T>::infinity();
  }
  return c;
}

namespace {

// What every view from one position shares: the camera, the offsets of the means to the
// position (D, [n, 3]), and per Gaussian the largest scale and the power threshold.
template <typename T>
struct CoverPosition {
  const CamT& K;
  ScreenK SK;
  T fx, fy, cx, cy, near, dil;
  const T* D;
  const T* smax;
  const T* pmin;
  std::size_t n;
};

// Pass 1 (vectorised): mb[i] = 1 for each Gaussian that may touch the image, by a footprint bound
// that can only over-estimate what pass 2 computes: λmax(J V Jᵀ) ≤ trace ≤ smax² (f/z)² (1 + (x² +
// y²)/z²), so the tile rectangle of the Gaussian lies inside mean ± 3·sqrt(that + dilation) (+1 px
// for the ceil).
template <typename T>
void mayTouchImage(const CoverPosition<T>& cp, const M3<T>& W, T ext, std::uint8_t* mb) {
  const T w00 = W(0, 0), w01 = W(0, 1), w02 = W(0, 2), w10 = W(1, 0), w11 = W(1, 1), w12 = W(1, 2), w20 = W(2, 0), w21 = W(2, 1),
          w22 = W(2, 2);
  const T* D = cp.D;
  const T* smax = cp.smax;
  const T* pmin = cp.pmin;
  const T fx = cp.fx, fy = cp.fy, cx = cp.cx, cy = cp.cy, near = cp.near, dil = cp.dil;
  const T fmax = std::max(fx, fy);
  const T wmax = static_cast<T>(cp.K.tiles_x * kTileSize), hmax = static_cast<T>(cp.K.tiles_y * kTileSize);
#pragma omp simd
  for (std::size_t i = 0; i < cp.n; ++i) {
    const T m0 = D[3 * i], m1 = D[3 * i + 1], m2 = D[3 * i + 2];
    const T pz = w20 * m0 + w21 * m1 + w22 * m2;
    const T px = w00 * m0 + w01 * m1 + w02 * m2;
    const T py = w10 * m0 + w11 * m1 + w12 * m2;
    const T iz = T(1) / std::max(pz, near);
    const T u = fx * px * iz + cx, v = fy * py * iz + cy;
    const T sf = smax[i] * fmax * iz;
    const T r = ext * std::sqrt(sf * sf * (T(1) + (px * px + py * py) * iz * iz) + dil) + T(1);
    const bool in = (pz > near) & (u + r >= T(0)) & (u - r < wmax) & (v + r >= T(0)) & (v - r < hmax) & (pmin[i] <= T(0));
    mb[i] = in ? 1 : 0;
  }
}

// Pass 2 for isotropic maps, in lanes: the EWA footprint of each candidate; the kept ones, in
// order, into s.vis. Lanes write plain arrays (the records are filled afterwards) and read inputs
// gathered first into contiguous arrays.
template <typename T>
void isoFootprints(const CoverPosition<T>& cp, const M3<T>& W, CoverScratch<T>& s) {
  using Vis = CoverGaussian<T>;
  const T w00 = W(0, 0), w01 = W(0, 1), w02 = W(0, 2), w10 = W(1, 0), w11 = W(1, 1), w12 = W(1, 2), w20 = W(2, 0), w21 = W(2, 1),
          w22 = W(2, 2);
  const std::size_t nc = s.cand.size();
  s.soa.resize(14 * nc);
  s.rects.resize(4 * nc);
  T *smean = s.soa.data() /* [nc, 2] */, *sa = smean + 2 * nc /* [nc, 3] conic */, *scov = sa + 3 * nc /* [nc, 3] */;
  T* sey = scov + 3 * nc;
  T *g0 = sey + nc, *g1 = g0 + nc, *g2 = g1 + nc, *gs = g2 + nc, *gp = gs + nc;
  const T* D = cp.D;
  for (std::size_t k = 0; k < nc; ++k) {
    const std::size_t i = s.cand[k];
    g0[k] = D[3 * i];
    g1[k] = D[3 * i + 1];
    g2[k] = D[3 * i + 2];
    gs[k] = cp.smax[i];
    gp[k] = cp.pmin[i];
  }
  std::int32_t* rc = s.rects.data();
  std::int32_t* ko = s.keep.data();
  const ScreenK SK = cp.SK;
#pragma omp simd
  for (std::size_t k = 0; k < nc; ++k) {
    const T m0 = g0[k], m1 = g1[k], m2 = g2[k];
    const T px = w00 * m0 + w01 * m1 + w02 * m2;
    const T py = w10 * m0 + w11 * m1 + w12 * m2;
    const T pz = w20 * m0 + w21 * m1 + w22 * m2;
    const T sc = gs[k];
    ko[k] = screenTermsIso<T>(px, py, pz, sc * sc, SK, &smean[2 * k], &scov[3 * k], &sa[3 * k], &rc[4 * k]) ? 1 : 0;
    sey[k] = rowReachOfLog(scov[3 * k + 2], -gp[k]);
  }
  std::size_t kept = 0;
  for (std::size_t k = 0; k < nc; ++k) {
    s.vis[kept] = Vis{smean[2 * k],  smean[2 * k + 1],
                      sa[3 * k],     sa[3 * k + 1],
                      sa[3 * k + 2], gp[k],
                      sey[k],        {rc[4 * k], rc[4 * k + 1], rc[4 * k + 2], rc[4 * k + 3]}};
    kept += static_cast<std::size_t>(ko[k]);
  }
  s.vis.resize(kept);
}

// Pass 2 for anisotropic maps, one Gaussian at a time (the covariance takes its rotation).
template <typename T>
void anisoFootprints(const CoverPosition<T>& cp, const GaussianParams<T>& g, const M3<T>& W, const RasterConfig& config,
                     CoverScratch<T>& s) {
  using Vis = CoverGaussian<T>;
  const T fx = cp.fx, fy = cp.fy, cx = cp.cx, cy = cp.cy, dil = cp.dil;
  for (std::size_t k = 0; k < s.cand.size(); ++k) {
    const std::size_t i = s.cand[k];
    s.keep[k] = 0;
    const V3<T> pc = W * V3<T>(cp.D[3 * i], cp.D[3 * i + 1], cp.D[3 * i + 2]);
    const T iz = T(1) / pc.z();
    const T mx = fx * pc.x() * iz + cx, my = fy * pc.y() * iz + cy;
    T A, B, C;
    projectCov(g, i, W, fx * iz, -fx * pc.x() * iz * iz, fy * iz, -fy * pc.y() * iz * iz, A, B, C);
    A += dil;
    C += dil;
    const T det = A * C - B * B;
    if (!(det > T(0))) continue;
    const T mid = T(0.5) * (A + C);
    const double r =
        std::ceil(config.sigma_extent * std::sqrt(static_cast<double>(mid + std::sqrt(std::max(T(0.1), mid * mid - det)))));
    s.vis[k] = Vis{mx, my, C / det, -B / det, A / det, cp.pmin[i], rowReachOfLog(C, -cp.pmin[i]), {0, 0, 0, 0}};
    s.keep[k] = tileRect(mx, my, r, cp.K.tiles_x, cp.K.tiles_y, s.vis[k].rect) ? 1 : 0;
  }
  std::size_t kept = 0;
  for (std::size_t k = 0; k < s.vis.size(); ++k) {
    if (s.keep[k]) s.vis[kept++] = s.vis[k];
  }
  s.vis.resize(kept);
}

// The pixels no Gaussian of the binned list contributes to, tile by tile.
template <typename T>
std::vector<std::uint8_t> coveredPixels(const CamT& K, const std::vector<CoverGaussian<T>>& vis, const CoverScratch<T>& s,
                                        int threads) {
  const int tiles = K.tiles_x * K.tiles_y;
  std::vector<std::uint8_t> covered(static_cast<std::size_t>(K.W) * K.H, 0);
#pragma omp parallel for schedule(dynamic, 1) num_threads(threads)
  for (int tile = 0; tile < tiles; ++tile) {
    const int x0 = (tile % K.tiles_x) * kTileSize, y0 = (tile / K.tiles_x) * kTileSize;
    const int nx = std::min(kTileSize, K.W - x0), ny = std::min(kTileSize, K.H - y0);
    alignas(64) T open[kRow];
    coverTileAny<T>(vis.data(), s.ids.data() + s.offsets[tile], s.offsets[tile + 1] - s.offsets[tile], x0, y0, nx, ny, open);
    for (int k = 0; k < kRow; ++k) {
      const int xx = k % kTileSize, yy = k / kTileSize;
      if (xx < nx && yy < ny) covered[static_cast<std::size_t>(y0 + yy) * K.W + x0 + xx] = open[k] == T(0);
    }
  }
  return covered;
}

}  // namespace

template <typename T>
std::vector<std::vector<std::uint8_t>> Rasterizer<T>::coverageViews(const GaussianParams<T>& g, const PinholeCamera& camera,
                                                                    const std::vector<Pose>& poses,
                                                                    const CoverageCache<T>* cache) const {
  camera.validate("rasterizer camera");
  std::vector<std::vector<std::uint8_t>> out;
  if (poses.empty()) return out;
  const Vec3f c0 = poses.front().translation();
  for (const Pose& p : poses) {
    if ((p.translation() - c0).norm() > 1e-6f) {
      throw ConfigError("rasterizer coverageViews: the poses must share one position");
    }
  }
  const CamT K = camOf(camera);
  const int tiles = K.tiles_x * K.tiles_y;
  // Shared by every view from this position: offsets to the centre; and by every view of this
  // map: the largest scale and the power threshold (from `cache` when given).
  const std::size_t n = g.n;
  CoverageCache<T> local;
  if (!cache) {
    local = prepareCoverage(g);
    cache = &local;
  }
  if (cache->smax.size() != n) throw ConfigError("rasterizer coverageViews: the coverage cache is for another map");
  // Scratch reused across calls on this thread (no fresh pages per candidate position). The
  // parallel loop below reads it through these references, which name the caller's instance.
  thread_local CoverScratch<T> scratch;
  std::vector<T>& d = scratch.d;
  d.resize(3 * n);
  T* const dp = d.data();
  const T c[3] = {static_cast<T>(c0.x()), static_cast<T>(c0.y()), static_cast<T>(c0.z())};
#pragma omp simd
  for (std::size_t i = 0; i < n; ++i) {
    dp[3 * i] = g.means[3 * i] - c[0];
    dp[3 * i + 1] = g.means[3 * i + 1] - c[1];
    dp[3 * i + 2] = g.means[3 * i + 2] - c[2];
  }
  const CoverPosition<T> cp{K,
                            screenK(K, config_, K.tiles_x, K.tiles_y),
                            static_cast<T>(K.fx),
                            static_cast<T>(K.fy),
                            static_cast<T>(K.cx),
                            static_cast<T>(K.cy),
                            static_cast<T>(config_.near_m),
                            static_cast<T>(config_.dilation_px2),
                            dp,
                            cache->smax.data(),
                            cache->min_power.data(),
                            n};
  std::vector<CoverGaussian<T>>& vis = scratch.vis;
  scratch.maybe.resize(n);
  // Raw pointers for the loops: a byte store through the vector could alias its own fields.
  std::uint8_t* const mb = scratch.maybe.data();
  std::vector<std::uint32_t>& cand = scratch.cand;
  for (const Pose& pose : poses) {
    const Eigen::Matrix3d Rd = pose.linear().cast<double>().transpose();
    const M3<T> W = Rd.cast<T>();
    mayTouchImage(cp, W, static_cast<T>(config_.sigma_extent), mb);
    // Branch-free compaction (about a third pass; a branch here mispredicts).
    cand.resize(n + 1);
    std::size_t nc = 0;
    for (std::size_t i = 0; i < n; ++i) {
      cand[nc] = static_cast<std::uint32_t>(i);
      nc += mb[i];
    }
    cand.resize(nc);
    vis.resize(nc);
    scratch.keep.resize(nc);
    if (g.scale_dims == 1)
      isoFootprints(cp, W, scratch);
    else
      anisoFootprints(cp, g, W, config_, scratch);
    // Bin (order within a tile does not matter for "any contributor").
    binByRect(
        vis.size(), [&vis](std::size_t k) { return vis[k].rect; }, vis.size(), [&vis](std::size_t k) { return vis[k].rect; },
        [](std::size_t k) { return static_cast<std::uint32_t>(k); }, tiles, K.tiles_x, scratch.offsets, scratch.ids);
    out.push_back(coveredPixels(K, vis, scratch, threadsFor(config_)));
  }
  return out;
}

template class Rasterizer<float>;
template class Rasterizer<double>;

}  // namespace occamview
