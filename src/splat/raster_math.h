#pragma once
// Inside the rasteriser (raster_*.cpp): the per-Gaussian terms every stage shares — the fast exp
// and log of the float kernels, the covariance and its projection, the screen terms of isotropic
// Gaussians, the tile rectangle and the rows a footprint reaches. Not an API.

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>
#include <type_traits>

#include "occamview/core/lanes.h"
#include "occamview/core/threads.h"
#include "occamview/splat/rasterizer.h"

namespace occamview::raster {

using simd::exp2Reduced;
using simd::Lanes;
using simd::mulAdd;
using simd::negMulAdd;

inline int threadsFor(const RasterConfig& c) { return resolveThreads(c.num_threads); }

template <typename T>
using M3 = Eigen::Matrix<T, 3, 3>;
template <typename T>
using V3 = Eigen::Matrix<T, 3, 1>;

// x clamped to [lo, hi], by value: std::clamp's references to temporaries keep GCC from
// vectorising the loops over Gaussians that use it.
template <typename T>
[[gnu::always_inline]] inline T clampValue(T x, T lo, T hi) {
  return x < lo ? lo : (x > hi ? hi : x);
}

// e^x with x clamped to [−80, 80], so that the result stays a normal number (e^±80 ≈ 1.8e∓35: no
// Gaussian scale or opacity logit of a real map is near); float by exp2Reduced (relative error
// ~2e-7), branch-free, so that loops over Gaussians vectorise. Double: std::exp of the clamped x
// (the gradient tests).
[[gnu::always_inline]] inline float expClamped(float x) {
  return exp2Reduced<float, std::int32_t>(clampValue(x, -80.f, 80.f) * 1.4426950408889634f);
}
inline double expClamped(double x) { return std::exp(clampValue(x, -80.0, 80.0)); }
// 2^x for x in [−125, 127], float by exp2Reduced (the kernels' exp), double by std::exp2.
[[gnu::always_inline]] inline float exp2Scalar(float x) { return exp2Reduced<float, std::int32_t>(x); }
inline double exp2Scalar(double x) { return std::exp2(x); }

template <typename T>
[[gnu::always_inline]] inline T sigmoid(T x) {
  return T(1) / (T(1) + expClamped(-x));
}

// Rotation matrix of the normalised quaternion q = (w, x, y, z).
template <typename T>
M3<T> quatToMat(const T* q) {
  const T n = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
  const T w = q[0] / n, x = q[1] / n, y = q[2] / n, z = q[3] / n;
  M3<T> R;
  R << 1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y), 2 * (x * y + w * z), 1 - 2 * (x * x + z * z),
      2 * (y * z - w * x), 2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y);
  return R;
}

// World covariance Σ of Gaussian i.
template <typename T>
M3<T> worldCov(const GaussianParams<T>& g, std::size_t i) {
  if (g.scale_dims == 1) {
    const T s = std::exp(g.log_scales[i]);
    return M3<T>::Identity() * (s * s);
  }
  const M3<T> R = quatToMat(g.rotations + 4 * i);
  V3<T> s;
  for (int k = 0; k < 3; ++k) s[k] = std::exp(g.log_scales[3 * i + k]);
  const M3<T> M = R * s.asDiagonal();
  return M * M.transpose();
}

// 2D covariance J (W Σ Wᵀ) Jᵀ of Gaussian i, J = [[j00, 0, j02], [0, j11, j12]]. Isotropic maps take
// the shortcut W Σ Wᵀ = s² I (W is a rotation), so the 3x3 products vanish.
template <typename T>
void projectCov(const GaussianParams<T>& g, std::size_t i, const M3<T>& W, T j00, T j02, T j11, T j12, T& A, T& B, T& C) {
  if (g.scale_dims == 1) {
    const T s = std::exp(g.log_scales[i]), s2 = s * s;
    A = s2 * (j00 * j00 + j02 * j02);
    B = s2 * (j02 * j12);
    C = s2 * (j11 * j11 + j12 * j12);
    return;
  }
  Eigen::Matrix<T, 2, 3> J;
  J << j00, 0, j02, 0, j11, j12;
  const Eigen::Matrix<T, 2, 2> cov = J * (W * worldCov(g, i) * W.transpose()) * J.transpose();
  A = cov(0, 0);
  B = cov(0, 1);
  C = cov(1, 1);
}

// Tiles touched by a footprint of radius r pixels around (mx, my): [x0, x1) x [y0, y1), clamped
// to the image's tiles; false when empty. Branch-free, so that loops over Gaussians vectorise.
template <typename T>
[[gnu::always_inline]] inline bool tileRect(T mx, T my, double r, int tiles_x, int tiles_y, std::int32_t* rect) {
  const double x = static_cast<double>(mx), y = static_cast<double>(my);
  const double tx = static_cast<double>(tiles_x), ty = static_cast<double>(tiles_y);
  rect[0] = static_cast<std::int32_t>(std::min(std::max(std::floor((x - r) / kTileSize), 0.0), tx));
  rect[2] = static_cast<std::int32_t>(std::min(std::max(std::floor((x + r) / kTileSize) + 1, 0.0), tx));
  rect[1] = static_cast<std::int32_t>(std::min(std::max(std::floor((y - r) / kTileSize), 0.0), ty));
  rect[3] = static_cast<std::int32_t>(std::min(std::max(std::floor((y + r) / kTileSize) + 1, 0.0), ty));
  return (rect[0] < rect[2]) & (rect[1] < rect[3]);
}

// The screen-space terms of one isotropic Gaussian (W Σ Wᵀ = s² I) with camera-frame centre
// (x, y, z), z > near: mean, 2D covariance with the dilation, its inverse (the conic) and the tile
// rectangle of the footprint, as projectCov + tileRect give them. Returns false (and zeros) when
// the covariance is degenerate or the rectangle empty. Written without branches so that loops
// over Gaussians vectorise.
struct ScreenK {
  float fx, fy, cx, cy, dil;
  double ext;
  int tiles_x, tiles_y;
};
template <typename T>
[[gnu::always_inline]] inline bool screenTermsIso(T x, T y, T z, T s2, const ScreenK& K, T* mean, T* cov, T* conic,
                                                  std::int32_t* rect) {
  const T fx = static_cast<T>(K.fx), fy = static_cast<T>(K.fy);
  const T iz = T(1) / z;
  const T j00 = fx * iz, j02 = -fx * x * iz * iz, j11 = fy * iz, j12 = -fy * y * iz * iz;
  const T A = s2 * (j00 * j00 + j02 * j02) + static_cast<T>(K.dil);
  const T B = s2 * (j02 * j12);
  const T C = s2 * (j11 * j11 + j12 * j12) + static_cast<T>(K.dil);
  const T det = A * C - B * B;
  const T mx = fx * x * iz + static_cast<T>(K.cx), my = fy * y * iz + static_cast<T>(K.cy);
  const T mid = T(0.5) * (A + C);
  const T lmax = mid + std::sqrt(std::max(T(0.1), mid * mid - det));
  const double r = std::ceil(K.ext * std::sqrt(static_cast<double>(lmax)));
  const bool ok = (det > T(0)) & tileRect(mx, my, r, K.tiles_x, K.tiles_y, rect);
  const T safe_det = ok ? det : T(1);
  mean[0] = ok ? mx : T(0);
  mean[1] = ok ? my : T(0);
  cov[0] = ok ? A : T(0);
  cov[1] = ok ? B : T(0);
  cov[2] = ok ? C : T(0);
  conic[0] = ok ? C / safe_det : T(0);
  conic[1] = ok ? -B / safe_det : T(0);
  conic[2] = ok ? A / safe_det : T(0);
  rect[0] = ok ? rect[0] : 0;  // (written out: an inner loop here would stop the vectoriser)
  rect[1] = ok ? rect[1] : 0;
  rect[2] = ok ? rect[2] : 0;
  rect[3] = ok ? rect[3] : 0;
  return ok;
}

// The exact tile test of one Gaussian (Projection::tile_mask), from its tile rectangle rect (x0,
// y0, x1, y1), mean, conic (a, b, c) and bound = 2L·1.002 + 0.01 with L = ln(opacity / alpha_min):
// the region where its α can reach alpha_min is Q(d) = a·dx² + 2b·dx·dy + c·dy² ≤ 2L around the
// mean, and a tile is reached when the least Q over its box of pixel centres is within the bound —
// 0 with the mean inside, else the least of the box's four edges' (on each a 1-D convex quadratic,
// its minimum clamped to the edge). The margin covers rounding (the float conic and Q, the kernels'
// approximate exp), so no contributing pixel is ever left out. Bit dy·2 + dx for each tile
// (x0 + dx, y0 + dy) of a rectangle of at most 2 × 2 tiles that is reached; 1 for a single tile
// (kept without the test), 15 for a larger rectangle (every tile kept). Branch-free, for lanes.
template <typename T>
[[gnu::always_inline]] inline std::int32_t tileMaskLanes(const std::int32_t* rect, T mx, T my, T a, T b, T c, T bound) {
  const std::int32_t w = rect[2] - rect[0], h = rect[3] - rect[1];
  const T nbc = -b / c, nba = -b / a;
  const T x0 = static_cast<T>(rect[0] * kTileSize) - mx, y0 = static_cast<T>(rect[1] * kTileSize) - my;
  std::int32_t m = 0;
#pragma GCC unroll 4
  for (int cell = 0; cell < 4; ++cell) {
    const int dx = cell & 1, dy = cell >> 1;
    const T xl = x0 + static_cast<T>(dx * kTileSize), xh = xl + T(kTileSize - 1);
    const T yl = y0 + static_cast<T>(dy * kTileSize), yh = yl + T(kTileSize - 1);
    const T ya = std::min(std::max(nbc * xl, yl), yh), yb = std::min(std::max(nbc * xh, yl), yh);
    const T xa = std::min(std::max(nba * yl, xl), xh), xb = std::min(std::max(nba * yh, xl), xh);
    const T q1 = a * xl * xl + T(2) * b * xl * ya + c * ya * ya, q2 = a * xh * xh + T(2) * b * xh * yb + c * yb * yb;
    const T q3 = a * xa * xa + T(2) * b * xa * yl + c * yl * yl, q4 = a * xb * xb + T(2) * b * xb * yh + c * yh * yh;
    const T qmin = std::min(std::min(q1, q2), std::min(q3, q4));
    const T inside = (xl <= T(0) && xh >= T(0) && yl <= T(0) && yh >= T(0)) ? T(0) : qmin;
    m |= inside <= bound ? (1 << cell) : 0;
  }
  // The cells of a rectangle of at most 2 × 2 tiles: (0, 0) always, (1, 0) when 2 wide, (0, 1) when
  // 2 tall, (1, 1) when both.
  const std::int32_t cells = 1 | (w == 2 ? 2 : 0) | (h == 2 ? 4 : 0) | (w == 2 && h == 2 ? 8 : 0);
  const std::int32_t small = m & cells;
  return w <= 0 || h <= 0 ? 0 : (w > 2 || h > 2 ? 15 : (w == 1 && h == 1 ? 1 : small));
}

struct CamT {
  double fx, fy, cx, cy;
  int W, H, tiles_x, tiles_y;
};

inline CamT camOf(const PinholeCamera& c) {
  return {
      c.fx, c.fy, c.cx, c.cy, c.width, c.height, (c.width + kTileSize - 1) / kTileSize, (c.height + kTileSize - 1) / kTileSize};
}

// The screen-space constants of screenTermsIso for a camera and the config's dilation and extent.
inline ScreenK screenK(const CamT& K, const RasterConfig& c, int tiles_x, int tiles_y) {
  return {static_cast<float>(K.fx),
          static_cast<float>(K.fy),
          static_cast<float>(K.cx),
          static_cast<float>(K.cy),
          static_cast<float>(c.dilation_px2),
          c.sigma_extent,
          tiles_x,
          tiles_y};
}

// Whether lane k of a tile block (k = row * kTileSize + column) is inside the nx x ny image part.
inline bool inTile(int k, int nx, int ny) { return k % kTileSize < nx && k / kTileSize < ny; }

// ln(x) for finite x > 0 (normal numbers): x = m·2^e with m in [√½, √2), ln m = 2·atanh(t) with
// t = (m − 1)/(m + 1), |t| < 0.172, by its series to t⁹ (truncation < 1e-9); relative error a few
// float ulps. Branch-free so that loops over it vectorise.
[[gnu::always_inline]] inline float logPos(float x) {
  const std::int32_t bits = std::bit_cast<std::int32_t>(x);
  // Exponent and mantissa, with the mantissa moved to [√½, √2) (0x3f3504f3 = √½).
  const std::int32_t shifted = bits - 0x3f3504f3;
  const std::int32_t e = shifted >> 23;
  const float m = std::bit_cast<float>((shifted & 0x007fffff) + 0x3f3504f3);
  const float t = (m - 1.f) / (m + 1.f), t2 = t * t;
  float q = 1.f / 9;
  q = q * t2 + 1.f / 7;
  q = q * t2 + 1.f / 5;
  q = q * t2 + 1.f / 3;
  q = q * t2 + 1.f;
  return static_cast<float>(e) * 0.693147180559945f + 2.f * t * q;
}
inline double logPos(double x) { return std::log(x); }

// Half height of the region where power ≥ −L for a Gaussian with 2D covariance entry C (yy): the
// largest power on row offset dy is −dy² / (2C), so the region is |dy| ≤ sqrt(2·C·L). Widened by
// 0.1 % and 0.02 px so that rounding (the float conic, the kernels' approximate exp) can never
// put a contributing pixel outside; −1 (no row) when L < 0, +inf when L = +inf.
template <typename T>
[[gnu::always_inline]] inline T rowReachOfLog(T C, T L) {
  const T h = std::sqrt(T(2) * C * (L > T(0) ? L : T(0))) * T(1.001) + T(0.02);
  return L >= T(0) ? h : T(-1);
}
// The rows where min(amax, o·e^power) ≥ amin, i.e. power ≥ ln(amin / o): L = ln(o / amin), for
// ln_o = ln(o). ln_amin is ln(alpha_min), or −inf when alpha_min = 0 (every row).
template <typename T>
[[gnu::always_inline]] inline T rowReach(T C, T ln_o, T ln_amin) {
  return rowReachOfLog(C, ln_o - ln_amin);
}

// Pixels processed together: a whole tile. Each Gaussian of the list updates all the tile rows it
// reaches in one vector sweep, so the compositing chain of one pixel (T depends on the previous T)
// overlaps with the other vectors of the sweep instead of stalling the pipeline.
constexpr int kRow = kTileSize * kTileSize;

// The kernels evaluate α before its cap in base 2, o·e^power = 2^t with t = power·log2(e) + log2 o,
// as one fused multiply-add per lane: for the row offset dy and the column offsets dx of a vector,
//   t = qb·dx·dy + (qa·dx² + (qc·dy² + log2 o)),  qa = −½·a·log2 e, qb = −b·log2 e, qc = −½·c·log2 e,
// with qa·dx² and qb·dx computed once per list entry and qc·dy² + log2 o once per row (log2 o comes
// with the projection). The forward and the backward kernels compute t (and from it α) by the same
// operations, so they agree on α exactly. A power above 0 can come from rounding only (the conic is
// positive definite); it is used as it is, like the reference rasteriser does (α is capped at
// alpha_max anyway).
constexpr double kLog2e = 1.4426950408889634;
// The clamp of t from below, −30·log2 e, which keeps exp2 in range: 2^t < e^-30 ≈ 1e-13 counts as
// e^-30. Below alpha_min for every alpha_min ≥ 1e-13 (the default is 1/255), so then it changes
// no output.
constexpr double kMinPower2 = -30.0 * kLog2e;

}  // namespace occamview::raster
