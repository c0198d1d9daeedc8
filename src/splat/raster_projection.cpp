// The rasteriser's projection stage: every Gaussian's camera-frame centre, 2D covariance (EWA,
// with the dilation), conic, opacity, footprint rectangle in tiles and the rows it reaches.
#include "occamview/core/error.h"
#include "occamview/splat/rasterizer.h"
#include "raster_math.h"

namespace occamview {

using namespace raster;

void RasterConfig::validate(const std::string& prefix) const {
  auto bad = [&](const char* field, double value, const char* rule) {
    throw ConfigError(prefix + field + ": " + std::to_string(value) + " is not " + rule);
  };
  if (!(alpha_max > 0 && alpha_max <= 1)) bad("alpha_max", alpha_max, "in (0, 1]");
  if (!(alpha_min >= 0 && alpha_min <= alpha_max)) bad("alpha_min", alpha_min, "in [0, alpha_max]");
  if (!(t_min >= 0 && t_min < 1)) bad("t_min", t_min, "in [0, 1)");
  if (!(near_m > 0)) bad("near_m", near_m, "> 0");
  if (!(sigma_extent > 0)) bad("sigma_extent", sigma_extent, "> 0");
  if (!(dilation_px2 >= 0)) bad("dilation_px2", dilation_px2, ">= 0");
  if (num_threads < 0) bad("num_threads", num_threads, ">= 0");
}

namespace {

// The world → camera transform of a projection (W = R_C_W, t) and the alpha threshold's log.
template <typename T>
struct ProjectionInput {
  const GaussianParams<T>& g;
  const CamT& K;
  const RasterConfig& config;
  M3<T> W;
  V3<T> t;
  T ln_amin;
  int tiles_x, tiles_y;
};

// Isotropic: the libm terms (opacity, scale) per chunk, then the projection in lanes.
template <typename T>
void projectIsotropic(const ProjectionInput<T>& in, Projection<T>& p) {
  const GaussianParams<T>& g = in.g;
  const std::size_t n = g.n;
  const ScreenK SK = screenK(in.K, in.config, in.tiles_x, in.tiles_y);
  const M3<T>& W = in.W;
  const T w00 = W(0, 0), w01 = W(0, 1), w02 = W(0, 2), w10 = W(1, 0), w11 = W(1, 1), w12 = W(1, 2), w20 = W(2, 0), w21 = W(2, 1),
          w22 = W(2, 2), t0 = in.t[0], t1 = in.t[1], t2 = in.t[2];
  const T near = static_cast<T>(in.config.near_m);
  const T ln_amin = in.ln_amin;
  constexpr std::size_t kChunk = 512;
  const std::size_t chunks = (n + kChunk - 1) / kChunk;
#pragma omp parallel for schedule(static) num_threads(threadsFor(in.config))
  for (std::size_t c = 0; c < chunks; ++c) {
    const std::size_t i0 = c * kChunk, i1 = std::min(n, i0 + kChunk);
    alignas(64) T s2[kChunk], ln_o[kChunk];
#pragma omp simd
    for (std::size_t i = i0; i < i1; ++i) {
      p.opacity[i] = sigmoid(g.opacity_logits[i]);
      ln_o[i - i0] = logPos(p.opacity[i]);
      p.log2_opacity[i] = ln_o[i - i0] * static_cast<T>(kLog2e);
      const T s = expClamped(g.log_scales[i]);
      s2[i - i0] = s * s;
    }
    const T* mu = g.means;
    T* pc = p.p_C.data();
#pragma omp simd
    for (std::size_t i = i0; i < i1; ++i) {
      const T m0 = mu[3 * i], m1 = mu[3 * i + 1], m2 = mu[3 * i + 2];
      const T x = w00 * m0 + w01 * m1 + w02 * m2 + t0;
      const T y = w10 * m0 + w11 * m1 + w12 * m2 + t1;
      const T z = w20 * m0 + w21 * m1 + w22 * m2 + t2;
      pc[3 * i] = x;
      pc[3 * i + 1] = y;
      pc[3 * i + 2] = z;
      const bool front = z > near;
      std::int32_t* rect = &p.tile_rect[4 * i];
      screenTermsIso<T>(x, y, front ? z : T(1), front ? s2[i - i0] : T(0), SK, &p.mean2d[2 * i], &p.cov2d[3 * i], &p.conic[3 * i],
                        rect);
      if (!front) rect[0] = rect[1] = rect[2] = rect[3] = 0;
      // (A non-empty rectangle means in front and kept; a bool here would stop the vectoriser.)
      p.row_reach[i] = rect[0] < rect[2] ? rowReach(p.cov2d[3 * i + 2], ln_o[i - i0], ln_amin) : T(-1);
    }
    // The exact tile test in lanes of its own, while the chunk is in cache.
    const T* m2 = p.mean2d.data();
    const T* cn = p.conic.data();
    const std::int32_t* rc = p.tile_rect.data();
    std::int32_t* mask = p.tile_mask.data();
    T* col_reach = p.col_reach.data();
    // A chunk of culled Gaussians only (most of a room map in one view: a chunk holds Gaussians
    // added together, from one view) gets what the two loops below give an empty rectangle.
    bool any = false;
    for (std::size_t i = i0; i < i1; ++i) any |= rc[4 * i] < rc[4 * i + 2];
    if (!any) {
      std::fill(mask + i0, mask + i1, 0);
      std::fill(col_reach + i0, col_reach + i1, T(-1));
      continue;
    }
#pragma omp simd
    for (std::size_t i = i0; i < i1; ++i) {
      mask[i] = tileMaskLanes<T>(rc + 4 * i, m2[2 * i], m2[2 * i + 1], cn[3 * i], cn[3 * i + 1], cn[3 * i + 2],
                                 T(2.004) * (ln_o[i - i0] - ln_amin) + T(0.01));  // 2L·1.002 + 0.01
    }
    // The column reach (as row_reach, from the covariance's xx term).
    const T* cov = p.cov2d.data();
#pragma omp simd
    for (std::size_t i = i0; i < i1; ++i) {
      const T h = rowReach(cov[3 * i], ln_o[i - i0], ln_amin);
      col_reach[i] = rc[4 * i] < rc[4 * i + 2] ? h : T(-1);
    }
  }
}

// Anisotropic: one Gaussian at a time (the covariance takes its rotation).
template <typename T>
void projectAnisotropic(const ProjectionInput<T>& in, Projection<T>& p) {
  const GaussianParams<T>& g = in.g;
  const CamT& K = in.K;
  const RasterConfig& config = in.config;
  const T fx = static_cast<T>(K.fx), fy = static_cast<T>(K.fy);
  const T near = static_cast<T>(config.near_m);
#pragma omp parallel for schedule(static) num_threads(threadsFor(config))
  for (std::size_t i = 0; i < g.n; ++i) {
    const V3<T> mu(g.means[3 * i], g.means[3 * i + 1], g.means[3 * i + 2]);
    const V3<T> pc = in.W * mu + in.t;
    for (int k = 0; k < 3; ++k) p.p_C[3 * i + k] = pc[k];
    p.opacity[i] = sigmoid(g.opacity_logits[i]);
    const T ln_o = logPos(p.opacity[i]);
    p.log2_opacity[i] = ln_o * static_cast<T>(kLog2e);
    if (!(pc.z() > near)) continue;
    const T iz = T(1) / pc.z();
    T A, B, C;
    projectCov(g, i, in.W, fx * iz, -fx * pc.x() * iz * iz, fy * iz, -fy * pc.y() * iz * iz, A, B, C);
    A += static_cast<T>(config.dilation_px2);
    C += static_cast<T>(config.dilation_px2);
    const T det = A * C - B * B;
    if (!(det > T(0))) continue;
    p.cov2d[3 * i] = A;
    p.cov2d[3 * i + 1] = B;
    p.cov2d[3 * i + 2] = C;
    p.conic[3 * i] = C / det;
    p.conic[3 * i + 1] = -B / det;
    p.conic[3 * i + 2] = A / det;
    const T mx = fx * pc.x() * iz + static_cast<T>(K.cx), my = fy * pc.y() * iz + static_cast<T>(K.cy);
    p.mean2d[2 * i] = mx;
    p.mean2d[2 * i + 1] = my;
    const T mid = T(0.5) * (A + C);
    const T lmax = mid + std::sqrt(std::max(T(0.1), mid * mid - det));
    const double r = std::ceil(config.sigma_extent * std::sqrt(static_cast<double>(lmax)));
    std::int32_t rect[4];
    if (!tileRect(mx, my, r, in.tiles_x, in.tiles_y, rect)) continue;
    std::copy(rect, rect + 4, &p.tile_rect[4 * i]);
    p.row_reach[i] = rowReach(C, ln_o, in.ln_amin);
    p.col_reach[i] = rowReach(A, ln_o, in.ln_amin);
    p.tile_mask[i] = tileMaskLanes<T>(rect, mx, my, p.conic[3 * i], p.conic[3 * i + 1], p.conic[3 * i + 2],
                                      T(2.004) * (ln_o - in.ln_amin) + T(0.01));
  }
}

}  // namespace

template <typename T>
void Rasterizer<T>::project(const GaussianParams<T>& g, const PinholeCamera& camera, const Pose& T_W_C, int tiles_x, int tiles_y,
                            Projection<T>& p) const {
  const CamT K = camOf(camera);
  const std::size_t n = g.n;
  p.p_C.resize(3 * n);
  p.mean2d.resize(2 * n);
  p.cov2d.resize(3 * n);
  p.conic.resize(3 * n);
  p.opacity.resize(n);
  p.log2_opacity.resize(n);
  if (g.scale_dims == 1) {  // the isotropic projection writes every field of every Gaussian
    p.tile_rect.resize(4 * n);
    p.row_reach.resize(n);
    p.col_reach.resize(n);
    p.tile_mask.resize(n);
  } else {  // the anisotropic one leaves a culled Gaussian's rectangle, reaches and mask
    p.tile_rect.assign(4 * n, 0);
    p.row_reach.assign(n, T(-1));
    p.col_reach.assign(n, T(-1));
    p.tile_mask.assign(n, 0);
  }
  const T ln_amin = config_.alpha_min > 0 ? static_cast<T>(std::log(config_.alpha_min)) : -std::numeric_limits<T>::infinity();
  const Eigen::Matrix3d Rd = T_W_C.linear().cast<double>().transpose();  // W = R_C_W
  const ProjectionInput<T> in{g,       K,       config_, Rd.cast<T>(), (-(Rd * T_W_C.translation().cast<double>())).cast<T>(),
                              ln_amin, tiles_x, tiles_y};
  if (g.scale_dims == 1)
    projectIsotropic(in, p);
  else
    projectAnisotropic(in, p);
}

template class Rasterizer<float>;
template class Rasterizer<double>;

}  // namespace occamview
