// The tile rasteriser (see rasterizer.h). Structure follows the reference 3DGS rasteriser
// (diff-gaussian-rasterization): project, bin into tiles, sort by depth, composite front to back;
// the backward pass walks each pixel's list from the back, recomputing T by division.

#include "occamview/splat/rasterizer.h"

#include <immintrin.h>
#include <omp.h>

#include <algorithm>
#include <cmath>
#include <bit>
#include <cstring>
#include <limits>
#include <numeric>
#include <type_traits>

#include "occamview/core/error.h"

namespace occamview {

namespace {

template <typename T>
using M3 = Eigen::Matrix<T, 3, 3>;
template <typename T>
using V3 = Eigen::Matrix<T, 3, 1>;

int threadsFor(const RasterConfig& c) { return c.num_threads > 0 ? c.num_threads : omp_get_max_threads(); }

// a·b + c with one rounding, on a float, a double or a GCC vector of them. The project builds with
// -ffp-contract=off (results must not depend on inlining), so the kernels say where they fuse. On
// 8 float lanes one vfmadd; elsewhere std::fma per lane (the AVX-512 copies: GCC makes the lanes
// one vector fma; the double lane: the gradient tests).
template <typename F>
[[gnu::always_inline]] inline F mulAdd(const F& a, const F& b, const F& c) {
  if constexpr (std::is_floating_point_v<F>) {
    return std::fma(a, b, c);
  } else if constexpr (sizeof(F) == 32 && std::is_same_v<std::remove_cvref_t<decltype(a[0])>, float>) {
    return std::bit_cast<F>(_mm256_fmadd_ps(std::bit_cast<__m256>(a), std::bit_cast<__m256>(b), std::bit_cast<__m256>(c)));
  } else {
    F r;
    for (int l = 0; l < static_cast<int>(sizeof(F) / sizeof(a[0])); ++l) r[l] = std::fma(a[l], b[l], c[l]);
    return r;
  }
}
// c − a·b with one rounding.
template <typename F>
[[gnu::always_inline]] inline F negMulAdd(const F& a, const F& b, const F& c) {
  return mulAdd(F{} - a, b, c);
}

// 2^f ≈ 1 + f·(c0 + f·(c1 + f·(c2 + f·(c3 + f·c4)))) on |f| ≤ ½: a near-minimax fit of relative
// error (Lawson-weighted least squares on Chebyshev nodes, the constant held at 1 so that 2^0 = 1
// exactly); 9.2e-8 relative in exact arithmetic, under 1.7e-7 evaluated in float (degree-6 Taylor:
// 1.2e-7 and one multiply-add more).
constexpr float kExp2Poly[5] = {6.931469776e-01f, 2.402224208e-01f, 5.550733749e-02f, 9.671512770e-03f,
                                1.326472534e-03f};

// 2^t for t in [−125, 127] (results stay normal), on a float or a vector of floats F with Int its
// same-size integer type: t = n + f with n = round(t) (the 1.5·2²³ shift: t + shift holds n in its
// low mantissa bits) and |f| ≤ ½; 2^f by kExp2Poly in Estrin's scheme, (1 + c0 f) + f²·((c1 + c2 f)
// + f²·(c3 + c4 f)), one multiply more than Horner's and half its latency; n added to the exponent
// field (bits(y) = bits(shift) + n and bits(shift) << 23 = 0 mod 2³², so bits(y) << 23 = n << 23).
// No table, no branch, no library call: the one exp of the float kernels, the projection and the
// coverage terms.
template <typename F, typename Int>
[[gnu::always_inline]] inline F exp2Reduced(const F& t) {
  constexpr float kShift = 12582912.f;
  const F y = t + kShift;
  const F f = t - (y - kShift);
  const F f2 = f * f;
  auto k = [](float v) { return F{} + v; };  // a constant in every lane
  const F p = mulAdd(f2, mulAdd(f2, mulAdd(f, k(kExp2Poly[4]), k(kExp2Poly[3])), mulAdd(f, k(kExp2Poly[2]), k(kExp2Poly[1]))),
                     mulAdd(f, k(kExp2Poly[0]), k(1.f)));
  return std::bit_cast<F>(std::bit_cast<Int>(p) + (std::bit_cast<Int>(y) << 23));
}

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
  R << 1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y),
      2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x),
      2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y);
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
void projectCov(const GaussianParams<T>& g, std::size_t i, const M3<T>& W, T j00, T j02, T j11, T j12, T& A, T& B,
                T& C) {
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

struct CamT {
  double fx, fy, cx, cy;
  int W, H, tiles_x, tiles_y;
};

CamT camOf(const PinholeCamera& c) {
  return {c.fx, c.fy, c.cx, c.cy, c.width, c.height, (c.width + kTileSize - 1) / kTileSize,
          (c.height + kTileSize - 1) / kTileSize};
}

// Counting sort of items into the tiles their rectangle ([x0, x1) x [y0, y1) in tile units, as
// `rectOf(k)` returns it) covers: offsets [tiles + 1], and ids (idOf(k)) in item order within each
// tile (the sort is stable). The counts need the rectangles only, in any order: countRect(c) for
// c < n_count gives the same rectangles (an empty one is skipped), for a caller whose items are a
// scattered order of an array it can read in sequence.
template <typename CountRect, typename RectOf, typename IdOf>
void binByRect(std::size_t n_count, CountRect countRect, std::size_t n, RectOf rectOf, IdOf idOf, int tiles,
               int tiles_x, std::vector<std::uint32_t>& offsets, std::vector<std::uint32_t>& ids) {
  // Rectangles of at most 2 × 2 tiles (nearly all: a footprint narrower than a tile) take a
  // branch-free path that visits four cells and adds 0 or 1 to each (a cell outside the
  // rectangle gets 0; the counters are padded so that every such index exists; a fill for a
  // cell outside goes to a spare slot at the end); larger ones loop.
  std::vector<std::uint32_t> count(static_cast<std::size_t>(tiles) + tiles_x + 2, 0);
  std::uint32_t* const cnt = count.data();
  for (std::size_t c = 0; c < n_count; ++c) {
    const std::int32_t* r = countRect(c);
    const int w = r[2] - r[0], h = r[3] - r[1];
    if (w <= 0 || h <= 0) continue;
    if (w <= 2 && h <= 2) {
      const int base = r[1] * tiles_x + r[0];
      const std::uint32_t wide = w == 2, tall = h == 2;
      cnt[base] += 1;  // w, h >= 1 for a binned rectangle
      cnt[base + 1] += wide;
      cnt[base + tiles_x] += tall;
      cnt[base + tiles_x + 1] += wide & tall;
      continue;
    }
    for (int ty = r[1]; ty < r[3]; ++ty) {
      for (int tx = r[0]; tx < r[2]; ++tx) ++cnt[ty * tiles_x + tx];
    }
  }
  offsets.assign(static_cast<std::size_t>(tiles) + 1, 0);
  for (int t = 0; t < tiles; ++t) offsets[t + 1] = offsets[t] + cnt[t];
  const std::uint32_t total = offsets[tiles];
  ids.resize(static_cast<std::size_t>(total) + 1);  // + the spare slot, dropped below
  std::vector<std::uint32_t> fill(count.size(), total);
  std::copy(offsets.begin(), offsets.end() - 1, fill.begin());
  std::uint32_t* const at = fill.data();
  std::uint32_t* const out = ids.data();
  for (std::size_t k = 0; k < n; ++k) {
    const std::int32_t* r = rectOf(k);
    const std::uint32_t id = idOf(k);
    const int w = r[2] - r[0], h = r[3] - r[1];
    if (w <= 2 && h <= 2) {
      const int base = r[1] * tiles_x + r[0];
      const std::uint32_t wide = w == 2, tall = h == 2, both = wide & tall;
      out[at[base]++] = id;
      out[wide ? at[base + 1] : total] = id;
      at[base + 1] += wide;
      out[tall ? at[base + tiles_x] : total] = id;
      at[base + tiles_x] += tall;
      out[both ? at[base + tiles_x + 1] : total] = id;
      at[base + tiles_x + 1] += both;
      continue;
    }
    for (int ty = r[1]; ty < r[3]; ++ty) {
      for (int tx = r[0]; tx < r[2]; ++tx) out[at[ty * tiles_x + tx]++] = id;
    }
  }
  ids.resize(total);
}

// Front to back by view depth, ties by index (deterministic).
template <typename T>
auto depthOrder(const Projection<T>& p) {
  return [&p](std::uint32_t a, std::uint32_t b) {
    const T za = p.p_C[3 * a + 2], zb = p.p_C[3 * b + 2];
    return za < zb || (za == zb && a < b);
  };
}

// The Gaussians that reach a tile, in depthOrder: a stable LSD radix sort, 8 bits a pass, of the
// depth's bit pattern. Every such depth is > near > 0, and positive floating-point numbers order
// as their bit patterns; ties keep index order. One sort of the visible Gaussians instead of one
// comparison sort per tile list (a Gaussian is in several lists), and no indirect comparisons.
template <typename T>
std::vector<std::uint32_t> visibleFrontToBack(const Projection<T>& p, std::size_t n) {
  using Key = std::conditional_t<std::is_same_v<T, float>, std::uint32_t, std::uint64_t>;
  static_assert(sizeof(Key) == sizeof(T));
  std::vector<Key> key, key2;
  std::vector<std::uint32_t> id, id2;
  key.reserve(n);
  id.reserve(n);
  for (std::size_t i = 0; i < n; ++i) {
    if (p.tile_rect[4 * i] >= p.tile_rect[4 * i + 2]) continue;  // culled or off the image
    key.push_back(std::bit_cast<Key>(p.p_C[3 * i + 2]));
    id.push_back(static_cast<std::uint32_t>(i));
  }
  const std::size_t m = key.size();
  key2.resize(m);
  id2.resize(m);
  for (unsigned shift = 0; shift < 8 * sizeof(Key); shift += 8) {
    std::size_t start[257] = {};
    for (std::size_t k = 0; k < m; ++k) ++start[((key[k] >> shift) & 255u) + 1];
    if (std::find(start + 1, start + 257, m) != start + 257) continue;  // one digit value: order kept
    for (int d = 0; d < 256; ++d) start[d + 1] += start[d];
    for (std::size_t k = 0; k < m; ++k) {
      const std::size_t at = start[(key[k] >> shift) & 255u]++;
      key2[at] = key[k];
      id2[at] = id[k];
    }
    key.swap(key2);
    id.swap(id2);
  }
  return id;
}

// Sorts Gaussians into tiles, front to back (each list in depthOrder).
template <typename T>
void binTiles(const Projection<T>& p, std::size_t n, int tiles, int tiles_x, std::vector<std::uint32_t>& offsets,
              std::vector<std::uint32_t>& ids) {
  const std::vector<std::uint32_t> order = visibleFrontToBack(p, n);
  // Counted in index order (the rectangles in sequence), filled in depth order.
  binByRect(
      n, [&](std::size_t i) { return &p.tile_rect[4 * i]; }, order.size(),
      [&](std::size_t k) { return &p.tile_rect[4 * order[k]]; }, [&](std::size_t k) { return order[k]; }, tiles,
      tiles_x, offsets, ids);
}

// An empty render of the camera's size: T = 1, nothing accumulated.
template <typename T>
void initRender(RenderOutput<T>& out, int width, int height) {
  out.width = width;
  out.height = height;
  const std::size_t np = static_cast<std::size_t>(width) * height;
  out.color.assign(3 * np, 0);
  out.depth.assign(np, 0);
  out.silhouette.assign(np, 0);
  out.final_T.assign(np, 1);
  out.n_contrib.assign(np, 0);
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

// One tile's list, read in place from the projection and the parameters: the kernels take each
// entry's terms once, as scalars, so a copy into per-tile arrays (what this was) only added a pass.
// The entries' lines are scattered (ids in depth order), so the kernels prefetch a few ahead.
template <typename T>
struct TileList {
  struct Entry {
    T mx, my, ca, cb, cc, log2_o, r, g, b, z, reach;
  };
  const std::uint32_t* ids;
  const T *mean2d, *conic, *log2_opacity, *rgb, *p_C, *row_reach;
  TileList(const Projection<T>& p, const GaussianParams<T>& g, const std::uint32_t* list)
      : ids(list), mean2d(p.mean2d.data()), conic(p.conic.data()), log2_opacity(p.log2_opacity.data()), rgb(g.rgb),
        p_C(p.p_C.data()), row_reach(p.row_reach.data()) {}
  [[gnu::always_inline]] Entry operator[](std::size_t j) const {
    const std::size_t i = ids[j];
    return {mean2d[2 * i], mean2d[2 * i + 1], conic[3 * i], conic[3 * i + 1], conic[3 * i + 2], log2_opacity[i],
            rgb[3 * i],    rgb[3 * i + 1],    rgb[3 * i + 2], p_C[3 * i + 2],  row_reach[i]};
  }
  [[gnu::always_inline]] void prefetch(std::size_t j) const {
    const std::size_t i = ids[j];
    __builtin_prefetch(mean2d + 2 * i);
    __builtin_prefetch(conic + 3 * i);
    __builtin_prefetch(log2_opacity + i);
    __builtin_prefetch(rgb + 3 * i);
    __builtin_prefetch(p_C + 3 * i + 2);
    __builtin_prefetch(row_reach + i);
  }
};
// How many entries ahead the kernels prefetch.
constexpr std::size_t kPrefetchAhead = 4;

// Pixels processed together: a whole tile. Each Gaussian of the list updates all the tile rows it
// reaches in one vector sweep, so the compositing chain of one pixel (T depends on the previous T)
// overlaps with the other vectors of the sweep instead of stalling the pipeline.
constexpr int kRow = kTileSize * kTileSize;

// The lanes [k0, k1) of a tile (k = row · kTileSize + column) on the rows y0 + row, row < ny,
// within |y − my| ≤ reach; false when there are none.
template <typename T>
[[gnu::always_inline]] inline bool reachRows(T my, T reach, int y0, int ny, int& k0, int& k1) {
  if (!(reach >= T(0))) return false;
  const T lo = std::ceil(my - reach) - static_cast<T>(y0), hi = std::floor(my + reach) - static_cast<T>(y0);
  const int r0 = lo > T(0) ? static_cast<int>(lo) : 0;
  const int r1 = hi < static_cast<T>(ny - 1) ? static_cast<int>(hi) : ny - 1;
  k0 = r0 * kTileSize;
  k1 = (r1 + 1) * kTileSize;
  return r0 <= r1;
}

// The images the forward pass writes (row-major, `width` pixels a row).
template <typename T>
struct ImageOut {
  T *color, *depth, *silhouette, *final_T;
  std::uint32_t* n_contrib;
  int width;
};

// Pairs of one forward tile: evaluated (live pixel on a row the entry reaches) and listed (live
// pixel, any entry of the list: what the loop would evaluate without the row bound).
struct TilePairs {
  std::uint64_t evaluated = 0, listed = 0;
};

// The pixel kernels are written once on GCC vector types of W lanes and compiled three times: 8
// float lanes (AVX2, the baseline), 16 float lanes (AVX-512, in functions built for it) and one
// double lane (the gradient tests). A tile row is kTileSize / W vectors. Lane masks are integer
// vectors (0 or −1 per lane); on AVX-512 the compiler turns them into mask registers.
template <typename T, int W>
struct Lanes {
  using V [[gnu::vector_size(W * sizeof(T))]] = T;
  using I [[gnu::vector_size(W * sizeof(T))]] = std::conditional_t<sizeof(T) == 4, std::int32_t, std::int64_t>;
  [[gnu::always_inline]] static V load(const T* p) {
    V v;
    std::memcpy(&v, p, sizeof v);
    return v;
  }
  [[gnu::always_inline]] static void store(T* p, const V& v) { std::memcpy(p, &v, sizeof v); }
  static constexpr bool kAvx2 = sizeof(T) == 4 && W == 8;
  [[gnu::always_inline]] static V min(const V& a, const V& b) {
    // (On 8 lanes GCC 12 makes a < b ? a : b with b = 0 a compare and an and: vminps is one.)
    if constexpr (kAvx2) return std::bit_cast<V>(_mm256_min_ps(std::bit_cast<__m256>(a), std::bit_cast<__m256>(b)));
    else return a < b ? a : b;
  }
  [[gnu::always_inline]] static V max(const V& a, const V& b) {
    if constexpr (kAvx2) return std::bit_cast<V>(_mm256_max_ps(std::bit_cast<__m256>(a), std::bit_cast<__m256>(b)));
    else return a > b ? a : b;
  }
  /// m ? a : b for a lane mask m (0 or −1 per lane). On 8 float lanes one blend on the sign bits;
  /// GCC's own select on an integer vector first tests it against 0 (two more compares).
  [[gnu::always_inline]] static V select(const I& m, const V& a, const V& b) {
    if constexpr (kAvx2) {
      return std::bit_cast<V>(
          _mm256_blendv_ps(std::bit_cast<__m256>(b), std::bit_cast<__m256>(a), std::bit_cast<__m256>(m)));
    } else {
      return m ? a : b;
    }
  }
  /// m ? a : 0 for a lane mask m.
  [[gnu::always_inline]] static V keep(const I& m, const V& a) { return std::bit_cast<V>(m & std::bit_cast<I>(a)); }
  /// Whether any lane of v is nonzero: one test on 8 float lanes.
  [[gnu::always_inline]] static bool any(const I& v) {
    if constexpr (kAvx2) {
      const __m256i b = std::bit_cast<__m256i>(v);
      return !_mm256_testz_si256(b, b);
    } else {
      bool r = false;
      for (int l = 0; l < W; ++l) r |= v[l] != 0;
      return r;
    }
  }
  [[gnu::always_inline]] static std::int64_t sum(const I& v) {
    std::int64_t s = 0;
    for (int l = 0; l < W; ++l) s += v[l];
    return s;
  }
  [[gnu::always_inline]] static T sum(const V& v) {
    T s = 0;
    for (int l = 0; l < W; ++l) s += v[l];
    return s;
  }
  /// 2^t for t in [−64, 0]: exp2Reduced for float, std::exp2 for double.
  [[gnu::always_inline]] static V exp2(const V& t) {
    if constexpr (sizeof(T) == 4) {
      return exp2Reduced<V, I>(t);
    } else {
      V r;
      for (int l = 0; l < W; ++l) r[l] = std::exp2(t[l]);
      return r;
    }
  }
};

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

// The per-entry column terms of one tile row's vectors.
template <typename T, int W>
struct ColumnTerms {
  using L = Lanes<T, W>;
  static constexpr int kVecs = kTileSize / W;
  typename L::V dx[kVecs], ax[kVecs], bx[kVecs];
  [[gnu::always_inline]] ColumnTerms(const T* X, T mx, T qa, T qb) {
    for (int h = 0; h < kVecs; ++h) {
      dx[h] = L::load(X + h * W) - mx;
      ax[h] = qa * dx[h] * dx[h];
      bx[h] = qb * dx[h];
    }
  }
};

// Forward compositing of one tile (up to 16 × 16 pixels from (px0, py), nx × ny inside the image),
// written straight into the images. Each list entry updates the tile rows it reaches (reachRows),
// a row at a time; the compositing chain of one pixel (T depends on the previous T) overlaps with
// the entry's other rows. A pixel that has stopped keeps its transmittance with the sign flipped
// (Tr < 0), which saves a separate "done" mask; lanes outside the image start stopped.
template <typename T, int W>
[[gnu::always_inline]] inline TilePairs compositeTile(const TileList<T>& L, std::size_t count, int px0, int py, int nx,
                                                     int ny, const RasterConfig& cfg, const ImageOut<T>& img) {
  using Ln = Lanes<T, W>;
  using V = typename Ln::V;
  using I = typename Ln::I;
  constexpr int kVecs = kTileSize / W;
  alignas(64) T Tr[kRow], C0[kRow], C1[kRow], C2[kRow], D[kRow], last[kRow], X[kTileSize];
  for (int k = 0; k < kRow; ++k) {
    Tr[k] = inTile(k, nx, ny) ? T(1) : T(-1);
    C0[k] = C1[k] = C2[k] = D[k] = last[k] = 0;
  }
  for (int c = 0; c < kTileSize; ++c) X[c] = static_cast<T>(px0 + c);
  const T amax = static_cast<T>(cfg.alpha_max), amin = static_cast<T>(cfg.alpha_min), tmin = static_cast<T>(cfg.t_min);
  const V zero{}, lo = zero + static_cast<T>(kMinPower2);
  const I sign = (I{} + 1) << (8 * sizeof(T) - 1);  // the sign bit of each lane
  TilePairs pairs;
  I evaluated{};  // −1 per evaluated pair, per lane
  std::int64_t active = nx * ny;
  for (std::size_t j = 0; j < count && active > 0; ++j) {
    pairs.listed += static_cast<std::uint64_t>(active);
    if (j + kPrefetchAhead < count) L.prefetch(j + kPrefetchAhead);
    const typename TileList<T>::Entry e = L[j];
    // Only the tile rows the Gaussian can contribute to: elsewhere α < alpha_min, nothing changes.
    int k0, k1;
    if (!reachRows(e.my, e.reach, py, ny, k0, k1)) continue;
    const T mx = e.mx, my = e.my, lo2 = e.log2_o, cr = e.r, cg = e.g, cbl = e.b, zz = e.z;
    const T qa = static_cast<T>(-0.5 * kLog2e) * e.ca, qb = static_cast<T>(-kLog2e) * e.cb,
            qc = static_cast<T>(-0.5 * kLog2e) * e.cc;
    const T jj = static_cast<T>(j + 1);
    const ColumnTerms<T, W> col(X, mx, qa, qb);
    I stopped{};  // −1 per pixel that stops at this entry
    for (int row = k0 / kTileSize; row < k1 / kTileSize; ++row) {
      const T dy = static_cast<T>(py + row) - my, cy = mulAdd(qc * dy, dy, lo2);
      for (int h = 0; h < kVecs; ++h) {
        const int k = row * kTileSize + h * W;
        const V t = mulAdd(col.bx[h], zero + dy, col.ax[h] + cy);
        const V alpha = Ln::min(Ln::exp2(Ln::max(t, lo)), zero + amax);
        const V tr = Ln::load(Tr + k);
        const I live = tr > zero;
        const I use = live & ~(alpha < amin);
        const V test = negMulAdd(tr, alpha, tr);  // tr · (1 − α)
        const I stop = use & (test < tmin);
        const I add = use & ~stop;
        const V w = Ln::keep(add, alpha * tr);
        Ln::store(C0 + k, mulAdd(zero + cr, w, Ln::load(C0 + k)));
        Ln::store(C1 + k, mulAdd(zero + cg, w, Ln::load(C1 + k)));
        Ln::store(C2 + k, mulAdd(zero + cbl, w, Ln::load(C2 + k)));
        Ln::store(D + k, mulAdd(zero + zz, w, Ln::load(D + k)));
        const V kept = Ln::select(add, test, tr);
        Ln::store(Tr + k, std::bit_cast<V>(std::bit_cast<I>(kept) ^ (stop & sign)));
        Ln::store(last + k, Ln::select(add, zero + jj, Ln::load(last + k)));
        evaluated += live;
        stopped += stop;
      }
    }
    if (Ln::any(stopped)) active += Ln::sum(stopped);  // (an entry where no pixel stops: most)
  }
  pairs.evaluated = static_cast<std::uint64_t>(-Ln::sum(evaluated));
  for (int yy = 0; yy < ny; ++yy) {
    const std::size_t row = static_cast<std::size_t>(py + yy) * static_cast<std::size_t>(img.width) + px0;
    for (int xx = 0; xx < nx; ++xx) {
      const int k = yy * kTileSize + xx;
      const std::size_t pi = row + xx;
      img.color[3 * pi] = C0[k];
      img.color[3 * pi + 1] = C1[k];
      img.color[3 * pi + 2] = C2[k];
      img.depth[pi] = D[k];
      // S = Σ α·T = 1 − final T (the sum telescopes: α·T = T − T·(1 − α)), one accumulator less.
      // They differ by rounding only.
      img.silhouette[pi] = T(1) - std::abs(Tr[k]);
      img.final_T[pi] = std::abs(Tr[k]);
      img.n_contrib[pi] = static_cast<std::uint32_t>(last[k]);
    }
  }
  return pairs;
}

// Per-pair gradient record of the backward pass: mean2d (2), conic (3), opacity, rgb (3), z.
constexpr int kRec = 10;

// Backward of one tile; accumulates per list entry into rec[j * kRec + ...]. The 3DGS recursion
// walks each pixel's list from its last contributor to the front, recovering T by division. What
// lies behind entry j enters dL/dα_j only through B = Σ_ch A_ch · dL/dch, where A_ch is the
// colour, depth or silhouette composited behind j (normalised by the transmittance at j) and the
// silhouette's "colour" is 1: dL/dα_j = T_j · (Σ_ch c_ch · dL/dch − B). A_ch ← A_ch + α(c_ch − A_ch)
// is linear, so B follows the same recursion with Σ_ch c_ch · dL/dch, and one value a pixel
// replaces the five A_ch.
template <typename T, int W>
[[gnu::always_inline]] inline std::uint64_t backwardTile(const TileList<T>& L, int px0, int py, int nx, int ny,
                                                        const RasterConfig& cfg, const T* finT,
                                                        const std::uint32_t* ncon, const T* dLc, const T* dLd,
                                                        const T* dLs, T* rec) {
  using Ln = Lanes<T, W>;
  using V = typename Ln::V;
  using I = typename Ln::I;
  constexpr int kVecs = kTileSize / W;
  using Int = std::remove_cvref_t<decltype(I{}[0])>;
  alignas(64) T Tr[kRow], B[kRow], X[kTileSize], G0[kRow], G1[kRow], G2[kRow], GD[kRow], GS[kRow];
  alignas(64) Int NC[kRow];
  std::uint32_t maxn = 0;
  for (int k = 0; k < kRow; ++k) {
    const bool in = inTile(k, nx, ny);
    Tr[k] = in ? finT[k] : T(1);
    B[k] = 0;
    NC[k] = in ? static_cast<Int>(ncon[k]) : Int(0);
    G0[k] = in ? dLc[3 * k] : T(0);
    G1[k] = in ? dLc[3 * k + 1] : T(0);
    G2[k] = in ? dLc[3 * k + 2] : T(0);
    GD[k] = in && dLd ? dLd[k] : T(0);
    GS[k] = in && dLs ? dLs[k] : T(0);
    if (in) maxn = std::max(maxn, ncon[k]);
  }
  for (int c = 0; c < kTileSize; ++c) X[c] = static_cast<T>(px0 + c);
  const T amax = static_cast<T>(cfg.alpha_max), amin = static_cast<T>(cfg.alpha_min);
  const V zero{}, one = zero + T(1), lo = zero + static_cast<T>(kMinPower2);
  const I amin_bits = std::bit_cast<I>(zero + amin), amax_bits = std::bit_cast<I>(zero + amax);
  I evaluated{};  // evaluated pairs, per lane
  for (std::int64_t j = static_cast<std::int64_t>(maxn) - 1; j >= 0; --j) {
    T* out = rec + j * kRec;  // each (tile, entry) record is written exactly once
    // The rows the forward pass evaluated: elsewhere α < alpha_min, so the entry changes nothing
    // there and its gradient is 0 (skipping them is exact).
    if (j >= static_cast<std::int64_t>(kPrefetchAhead)) L.prefetch(static_cast<std::size_t>(j) - kPrefetchAhead);
    const typename TileList<T>::Entry e = L[static_cast<std::size_t>(j)];
    int k0, k1;
    if (!reachRows(e.my, e.reach, py, ny, k0, k1)) {
      std::fill(out, out + kRec, T(0));
      continue;
    }
    const T mx = e.mx, my = e.my, a = e.ca, b = e.cb, c = e.cc, lo2 = e.log2_o;
    const T cr = e.r, cg = e.g, cbl = e.b, zz = e.z;
    const T qa = static_cast<T>(-0.5 * kLog2e) * a, qb = static_cast<T>(-kLog2e) * b,
            qc = static_cast<T>(-0.5 * kLog2e) * c;
    const I jv = I{} + static_cast<Int>(j);
    const ColumnTerms<T, W> col(X, mx, qa, qb);
    // Σ over pixels of dL/dpower times dx, dy, dx², dx·dy and dy² give the conic and mean terms:
    // dpower/dmx = a·dx + b·dy, dpower/dmy = b·dx + c·dy, dpower/da = −½dx², /db = −dx·dy, /dc = −½dy².
    // And dL/do = Σ G·dL/dα = Σ (dL/dpower) / o, as dL/dpower = o·G·dL/dα.
    V s_p{}, s_x{}, s_y{}, s_xx{}, s_xy{}, s_yy{}, s_r{}, s_g{}, s_bl{}, s_z{};
    for (int row = k0 / kTileSize; row < k1 / kTileSize; ++row) {
      const T dy = static_cast<T>(py + row) - my, cy = mulAdd(qc * dy, dy, lo2);
      V row_p{}, row_px{};  // this row's Σ dL/dpower and Σ dL/dpower · dx
      for (int h = 0; h < kVecs; ++h) {
        const int k = row * kTileSize + h * W;
        const V t = mulAdd(col.bx[h], zero + dy, col.ax[h] + cy);
        const V raw = Ln::exp2(Ln::max(t, lo));  // o·G
        const V alpha = Ln::min(raw, zero + amax);  // as in the forward pass
        // Pixel k is evaluated for the entries j < ncon[k]. (Integer compare, and the masks as
        // nested selects: GCC 12 splits some 16-lane float-compare masks into scalar compares.)
        I nc;
        std::memcpy(&nc, NC + k, sizeof nc);
        const I live = nc > jv;
        // α ≥ alpha_min and α < alpha_max as integer compares of the bit patterns (the same order
        // for alpha_min ≥ 0: a negative α is a negative integer).
        const I abits = std::bit_cast<I>(alpha);
        const I use = live & (abits >= amin_bits);
        const V ua = Ln::keep(use, alpha);  // α where used, else 0
        const V Tj = Ln::load(Tr + k) / (one - ua);
        const V g0 = Ln::load(G0 + k), g1 = Ln::load(G1 + k), g2 = Ln::load(G2 + k), gd = Ln::load(GD + k);
        const V cgs = mulAdd(zero + zz, gd, mulAdd(zero + cbl, g2, mulAdd(zero + cg, g1, mulAdd(zero + cr, g0, Ln::load(GS + k)))));
        const V bk = Ln::load(B + k);
        const V diff = cgs - bk;
        // dL/dα, where α is not clamped at alpha_max (there it does not depend on o or power).
        // (α < alpha_max ⇔ o·G < alpha_max where α is used.)
        const V dA = Ln::keep(use & (abits < amax_bits), Tj * diff);
        const V w = ua * Tj;
        const V dpw = raw * dA;  // dL/dpower
        s_r = mulAdd(w, g0, s_r);
        s_g = mulAdd(w, g1, s_g);
        s_bl = mulAdd(w, g2, s_bl);
        s_z = mulAdd(w, gd, s_z);
        row_p += dpw;
        row_px = mulAdd(dpw, col.dx[h], row_px);
        s_xx = mulAdd(dpw, col.dx[h] * col.dx[h], s_xx);
        Ln::store(B + k, mulAdd(ua, diff, bk));
        Ln::store(Tr + k, Tj);
        evaluated -= live;
      }
      s_p += row_p;
      s_x += row_px;
      s_y = mulAdd(row_p, zero + dy, s_y);
      s_xy = mulAdd(row_px, zero + dy, s_xy);
      s_yy = mulAdd(row_p, zero + dy * dy, s_yy);
    }
    const T px = Ln::sum(s_x), py_ = Ln::sum(s_y);
    out[0] = a * px + b * py_;
    out[1] = b * px + c * py_;
    out[2] = T(-0.5) * Ln::sum(s_xx);
    out[3] = -Ln::sum(s_xy);
    out[4] = T(-0.5) * Ln::sum(s_yy);
    out[5] = Ln::sum(s_p) * exp2Scalar(-lo2);  // 1 / o as the kernels' own 2^(−log2 o)
    out[6] = Ln::sum(s_r);
    out[7] = Ln::sum(s_g);
    out[8] = Ln::sum(s_bl);
    out[9] = Ln::sum(s_z);
  }
  return static_cast<std::uint64_t>(Ln::sum(evaluated));
}

// The float kernels exist twice: the baseline (AVX2 + FMA, what the project is built for) and an
// AVX-512 build of the same template, chosen at run time (simdLevel()).
TilePairs compositeTileF8(const TileList<float>& L, std::size_t count, int px0, int py, int nx, int ny,
                          const RasterConfig& cfg, const ImageOut<float>& img) {
  return compositeTile<float, 8>(L, count, px0, py, nx, ny, cfg, img);
}
OCCAMVIEW_TARGET_AVX512 TilePairs compositeTileF16(const TileList<float>& L, std::size_t count, int px0, int py,
                                                   int nx, int ny, const RasterConfig& cfg,
                                                   const ImageOut<float>& img) {
  return compositeTile<float, 16>(L, count, px0, py, nx, ny, cfg, img);
}
std::uint64_t backwardTileF8(const TileList<float>& L, int px0, int py, int nx, int ny, const RasterConfig& cfg,
                             const float* finT, const std::uint32_t* ncon, const float* dLc, const float* dLd,
                             const float* dLs, float* rec) {
  return backwardTile<float, 8>(L, px0, py, nx, ny, cfg, finT, ncon, dLc, dLd, dLs, rec);
}
OCCAMVIEW_TARGET_AVX512 std::uint64_t backwardTileF16(const TileList<float>& L, int px0, int py, int nx, int ny,
                                                      const RasterConfig& cfg, const float* finT,
                                                      const std::uint32_t* ncon, const float* dLc, const float* dLd,
                                                      const float* dLs, float* rec) {
  return backwardTile<float, 8>(L, px0, py, nx, ny, cfg, finT, ncon, dLc, dLd, dLs, rec);
}

template <typename T>
TilePairs compositeRowAny(const TileList<T>& L, std::size_t count, int px0, int py, int nx, int ny,
                          const RasterConfig& cfg, const ImageOut<T>& img) {
  if constexpr (std::is_same_v<T, float>) {
    return simdLevel() == SimdLevel::kAvx512 ? compositeTileF16(L, count, px0, py, nx, ny, cfg, img)
                                             : compositeTileF8(L, count, px0, py, nx, ny, cfg, img);
  }
  else return compositeTile<T, 1>(L, count, px0, py, nx, ny, cfg, img);
}
template <typename T>
std::uint64_t backwardRowAny(const TileList<T>& L, int px0, int py, int nx, int ny, const RasterConfig& cfg,
                             const T* finT, const std::uint32_t* ncon, const T* dLc, const T* dLd, const T* dLs,
                             T* rec) {
  if constexpr (std::is_same_v<T, float>) {
    return simdLevel() == SimdLevel::kAvx512 ? backwardTileF16(L, px0, py, nx, ny, cfg, finT, ncon, dLc, dLd, dLs, rec)
                                             : backwardTileF8(L, px0, py, nx, ny, cfg, finT, ncon, dLc, dLd, dLs, rec);
  }
  else return backwardTile<T, 1>(L, px0, py, nx, ny, cfg, finT, ncon, dLc, dLd, dLs, rec);
}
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
[[gnu::always_inline]] inline void coverTile(const CoverGaussian<T>* vis, const std::uint32_t* ids, std::size_t count,
                                             int x0, int y0, int nx, int ny, T* open) {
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

void coverTileF2(const CoverGaussian<float>* vis, const std::uint32_t* ids, std::size_t count, int x0, int y0, int nx,
                 int ny, float* open) {
  coverTile<float>(vis, ids, count, x0, y0, nx, ny, open);
}
OCCAMVIEW_TARGET_AVX512 void coverTileF512(const CoverGaussian<float>* vis, const std::uint32_t* ids, std::size_t count,
                                    int x0, int y0, int nx, int ny, float* open) {
  coverTile<float>(vis, ids, count, x0, y0, nx, ny, open);
}

template <typename T>
void coverTileAny(const CoverGaussian<T>* vis, const std::uint32_t* ids, std::size_t count, int x0, int y0, int nx,
                  int ny, T* open) {
  if constexpr (std::is_same_v<T, float>) {
    if (simdLevel() == SimdLevel::kAvx512) coverTileF512(vis, ids, count, x0, y0, nx, ny, open);
    else coverTileF2(vis, ids, count, x0, y0, nx, ny, open);
  }
  else coverTile<T>(vis, ids, count, x0, y0, nx, ny, open);
}

}  // namespace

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

template <typename T>
Projection<T> Rasterizer<T>::project(const GaussianParams<T>& g, const PinholeCamera& camera, const Pose& T_W_C,
                                     int tiles_x, int tiles_y) const {
  const CamT K = camOf(camera);
  Projection<T> p;
  const std::size_t n = g.n;
  p.p_C.resize(3 * n);
  p.mean2d.resize(2 * n);
  p.cov2d.resize(3 * n);
  p.conic.resize(3 * n);
  p.opacity.resize(n);
  p.log2_opacity.resize(n);
  p.tile_rect.assign(4 * n, 0);
  p.row_reach.assign(n, T(-1));
  const T ln_amin = config_.alpha_min > 0 ? static_cast<T>(std::log(config_.alpha_min))
                                          : -std::numeric_limits<T>::infinity();
  const Eigen::Matrix3d Rd = T_W_C.linear().cast<double>().transpose();  // W = R_C_W
  const M3<T> W = Rd.cast<T>();
  const V3<T> t = (-(Rd * T_W_C.translation().cast<double>())).cast<T>();
  const T fx = static_cast<T>(K.fx), fy = static_cast<T>(K.fy);
  const T near = static_cast<T>(config_.near_m);
  if (g.scale_dims == 1) {
    // Isotropic: the libm terms (opacity, scale) per chunk, then the projection in lanes.
    const ScreenK SK{static_cast<float>(K.fx), static_cast<float>(K.fy),    static_cast<float>(K.cx),
                     static_cast<float>(K.cy), static_cast<float>(config_.dilation_px2), config_.sigma_extent,
                     tiles_x,                  tiles_y};
    const T w00 = W(0, 0), w01 = W(0, 1), w02 = W(0, 2), w10 = W(1, 0), w11 = W(1, 1), w12 = W(1, 2),
            w20 = W(2, 0), w21 = W(2, 1), w22 = W(2, 2), t0 = t[0], t1 = t[1], t2 = t[2];
    constexpr std::size_t kChunk = 512;
    const std::size_t chunks = (n + kChunk - 1) / kChunk;
#pragma omp parallel for schedule(static) num_threads(threadsFor(config_))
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
        screenTermsIso<T>(x, y, front ? z : T(1), front ? s2[i - i0] : T(0), SK, &p.mean2d[2 * i], &p.cov2d[3 * i],
                          &p.conic[3 * i], rect);
        if (!front) rect[0] = rect[1] = rect[2] = rect[3] = 0;
        // (A non-empty rectangle means in front and kept; a bool here would stop the vectoriser.)
        p.row_reach[i] = rect[0] < rect[2] ? rowReach(p.cov2d[3 * i + 2], ln_o[i - i0], ln_amin) : T(-1);
      }
    }
    return p;
  }
#pragma omp parallel for schedule(static) num_threads(threadsFor(config_))
  for (std::size_t i = 0; i < n; ++i) {
    const V3<T> mu(g.means[3 * i], g.means[3 * i + 1], g.means[3 * i + 2]);
    const V3<T> pc = W * mu + t;
    for (int k = 0; k < 3; ++k) p.p_C[3 * i + k] = pc[k];
    p.opacity[i] = sigmoid(g.opacity_logits[i]);
    const T ln_o = logPos(p.opacity[i]);
    p.log2_opacity[i] = ln_o * static_cast<T>(kLog2e);
    if (!(pc.z() > near)) continue;
    const T iz = T(1) / pc.z();
    T A, B, C;
    projectCov(g, i, W, fx * iz, -fx * pc.x() * iz * iz, fy * iz, -fy * pc.y() * iz * iz, A, B, C);
    A += static_cast<T>(config_.dilation_px2);
    C += static_cast<T>(config_.dilation_px2);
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
    const double r = std::ceil(config_.sigma_extent * std::sqrt(static_cast<double>(lmax)));
    std::int32_t rect[4];
    if (!tileRect(mx, my, r, tiles_x, tiles_y, rect)) continue;
    std::copy(rect, rect + 4, &p.tile_rect[4 * i]);
    p.row_reach[i] = rowReach(C, ln_o, ln_amin);
  }
  return p;
}

template <typename T>
RenderOutput<T> Rasterizer<T>::forward(const GaussianParams<T>& g, const PinholeCamera& camera,
                                       const Pose& T_W_C) const {
  camera.validate("rasterizer camera");
  const CamT K = camOf(camera);
  RenderOutput<T> out;
  initRender(out, K.W, K.H);
  out.proj = project(g, camera, T_W_C, K.tiles_x, K.tiles_y);
  const int tiles = K.tiles_x * K.tiles_y;
  const int threads = threadsFor(config_);
  binTiles(out.proj, g.n, tiles, K.tiles_x, out.tile_offsets, out.tile_ids);
  std::uint64_t pairs = 0, listed = 0;
  const ImageOut<T> img{out.color.data(), out.depth.data(), out.silhouette.data(), out.final_T.data(),
                        out.n_contrib.data(), K.W};
#pragma omp parallel num_threads(threads) reduction(+ : pairs, listed)
  {
#pragma omp for schedule(dynamic, 1)
    for (int tile = 0; tile < tiles; ++tile) {
      const std::uint32_t b = out.tile_offsets[tile], e = out.tile_offsets[tile + 1];
      const TileList<T> L(out.proj, g, out.tile_ids.data() + b);
      const int tx = tile % K.tiles_x, ty = tile / K.tiles_x;
      const int x0 = tx * kTileSize, y0 = ty * kTileSize;
      const int nx = std::min(kTileSize, K.W - x0), ny = std::min(kTileSize, K.H - y0);
      const TilePairs tp = compositeRowAny<T>(L, e - b, x0, y0, nx, ny, config_, img);
      pairs += tp.evaluated;
      listed += tp.listed;
    }
  }
  out.pairs_evaluated = pairs;
  out.pairs_listed = listed;
  return out;
}

template <typename T>
GaussianGrads<T> Rasterizer<T>::backward(const GaussianParams<T>& g, const PinholeCamera& camera,
                                         const Pose& T_W_C, const RenderOutput<T>& fwd,
                                         const std::vector<T>& dL_dcolor, const std::vector<T>& dL_ddepth,
                                         const std::vector<T>& dL_dsil, std::uint64_t* pairs_evaluated,
                                         std::uint64_t* pairs_listed) const {
  const CamT K = camOf(camera);
  const std::size_t np = static_cast<std::size_t>(K.W) * K.H;
  if (dL_dcolor.size() != 3 * np || (!dL_ddepth.empty() && dL_ddepth.size() != np) ||
      (!dL_dsil.empty() && dL_dsil.size() != np) || fwd.width != K.W || fwd.height != K.H) {
    throw ConfigError("rasterizer backward: gradient images do not match the render");
  }
  const int tiles = K.tiles_x * K.tiles_y;
  const int threads = threadsFor(config_);
  // One record per (tile, list entry), reduced afterwards in tile order: deterministic. The
  // buffer is reused between calls (no page faults); entries a tile never reaches are zeroed.
  thread_local std::vector<T> rec_buffer;  // the caller's thread: OpenMP workers use the pointer
  rec_buffer.resize(static_cast<std::size_t>(fwd.tile_ids.size()) * kRec);
  T* const rec = rec_buffer.data();
  std::uint64_t pairs = 0;
#pragma omp parallel num_threads(threads) reduction(+ : pairs)
  {
    std::vector<T> buf(6 * kRow, T(0));
    T *gc = buf.data(), *gd = gc + 3 * kRow, *gs = gd + kRow, *fin = gs + kRow;
    std::vector<std::uint32_t> nc(kRow, 0);
#pragma omp for schedule(dynamic, 1)
    for (int tile = 0; tile < tiles; ++tile) {
      const std::uint32_t b = fwd.tile_offsets[tile], e = fwd.tile_offsets[tile + 1];
      if (b == e) continue;
      const TileList<T> L(fwd.proj, g, fwd.tile_ids.data() + b);
      std::fill(nc.begin(), nc.end(), 0u);
      const int tx = tile % K.tiles_x, ty = tile / K.tiles_x;
      const int x0 = tx * kTileSize, y0 = ty * kTileSize;
      const int nx = std::min(kTileSize, K.W - x0), ny = std::min(kTileSize, K.H - y0);
      for (int yy = 0; yy < ny; ++yy) {
        for (int xx = 0; xx < nx; ++xx) {
          const int k = yy * kTileSize + xx;
          const std::size_t pi = static_cast<std::size_t>(y0 + yy) * K.W + x0 + xx;
          for (int ch = 0; ch < 3; ++ch) gc[3 * k + ch] = dL_dcolor[3 * pi + ch];
          gd[k] = dL_ddepth.empty() ? T(0) : dL_ddepth[pi];
          gs[k] = dL_dsil.empty() ? T(0) : dL_dsil[pi];
          fin[k] = fwd.final_T[pi];
          nc[k] = fwd.n_contrib[pi];
        }
      }
      pairs += backwardRowAny<T>(L, x0, y0, nx, ny, config_, fin, nc.data(), gc, gd, gs,
                                 rec + std::size_t(b) * kRec);
      std::uint32_t reached = 0;
      for (int k = 0; k < kRow; ++k) reached = std::max(reached, inTile(k, nx, ny) ? nc[k] : 0u);
      std::fill(rec + (std::size_t(b) + reached) * kRec, rec + std::size_t(e) * kRec, T(0));
    }
  }
  if (pairs_evaluated) *pairs_evaluated = pairs;
  if (pairs_listed) {
    *pairs_listed = 0;
    for (const std::uint32_t c : fwd.n_contrib) *pairs_listed += c;
  }
  // Reduce per Gaussian in tile order.
  const std::size_t n = g.n;
  thread_local std::vector<T> acc_buffer;
  acc_buffer.assign(n * kRec, T(0));
  T* const acc = acc_buffer.data();
  for (std::size_t k = 0; k < fwd.tile_ids.size(); ++k) {
    T* a = &acc[fwd.tile_ids[k] * kRec];
    const T* r = &rec[k * kRec];
    for (int c = 0; c < kRec; ++c) a[c] += r[c];
  }
  GaussianGrads<T> gr;
  gr.means.assign(3 * n, 0);
  gr.log_scales.assign(static_cast<std::size_t>(g.scale_dims) * n, 0);
  gr.rotations.assign(g.rotations ? 4 * n : 0, 0);
  gr.opacity_logits.assign(n, 0);
  gr.rgb.assign(3 * n, 0);
  const Eigen::Matrix3d Rd = T_W_C.linear().cast<double>().transpose();
  const M3<T> W = Rd.cast<T>();
  const T fx = static_cast<T>(K.fx), fy = static_cast<T>(K.fy);
  const Projection<T>& p = fwd.proj;
#pragma omp parallel for schedule(static) num_threads(threads)
  for (std::size_t i = 0; i < n; ++i) {
    const T* a = &acc[i * kRec];
    const T o = p.opacity[i];
    gr.opacity_logits[i] = a[5] * o * (T(1) - o);
    for (int c = 0; c < 3; ++c) gr.rgb[3 * i + c] = a[6 + c];
    if (p.tile_rect[4 * i] >= p.tile_rect[4 * i + 2]) continue;  // culled: no geometry gradient
    const V3<T> pc(p.p_C[3 * i], p.p_C[3 * i + 1], p.p_C[3 * i + 2]);
    const T iz = T(1) / pc.z(), iz2 = iz * iz;
    // conic (a, b, c) → cov2d (A, B, C): dL/dΣ' = −M Gm M with Gm = [[ga, gb/2], [gb/2, gc]].
    Eigen::Matrix<T, 2, 2> Mc, Gm;
    Mc << p.conic[3 * i], p.conic[3 * i + 1], p.conic[3 * i + 1], p.conic[3 * i + 2];
    Gm << a[2], a[3] / 2, a[3] / 2, a[4];
    const Eigen::Matrix<T, 2, 2> Gs = -Mc * Gm * Mc;  // symmetric dL/dΣ'
    Eigen::Matrix<T, 2, 3> J;
    J << fx * iz, 0, -fx * pc.x() * iz2, 0, fy * iz, -fy * pc.y() * iz2;
    const M3<T> Sig = worldCov(g, i);
    const M3<T> V = W * Sig * W.transpose();
    const M3<T> dL_dV = J.transpose() * Gs * J;
    const Eigen::Matrix<T, 2, 3> dL_dJ = T(2) * Gs * J * V;
    V3<T> dL_dpc = V3<T>::Zero();
    // J's dependence on the camera-frame centre.
    dL_dpc.x() += dL_dJ(0, 2) * (-fx * iz2);
    dL_dpc.y() += dL_dJ(1, 2) * (-fy * iz2);
    dL_dpc.z() += dL_dJ(0, 0) * (-fx * iz2) + dL_dJ(0, 2) * (T(2) * fx * pc.x() * iz2 * iz) +
                  dL_dJ(1, 1) * (-fy * iz2) + dL_dJ(1, 2) * (T(2) * fy * pc.y() * iz2 * iz);
    // mean2d and depth.
    dL_dpc.x() += a[0] * fx * iz;
    dL_dpc.y() += a[1] * fy * iz;
    dL_dpc.z() += a[0] * (-fx * pc.x() * iz2) + a[1] * (-fy * pc.y() * iz2) + a[9];
    const V3<T> dL_dmu = W.transpose() * dL_dpc;
    for (int c = 0; c < 3; ++c) gr.means[3 * i + c] = dL_dmu[c];
    const M3<T> dL_dSig = W.transpose() * dL_dV * W;
    if (g.scale_dims == 1) {
      const T s = expClamped(g.log_scales[i]);  // as the projection computed it
      gr.log_scales[i] = T(2) * s * s * dL_dSig.trace();
    } else {
      const T* q = g.rotations + 4 * i;
      const M3<T> R = quatToMat(q);
      V3<T> s;
      for (int k = 0; k < 3; ++k) s[k] = std::exp(g.log_scales[3 * i + k]);
      const M3<T> M = R * s.asDiagonal();
      const M3<T> dL_dM = T(2) * dL_dSig * M;  // Σ = M Mᵀ, dL/dΣ symmetric
      for (int k = 0; k < 3; ++k) gr.log_scales[3 * i + k] = s[k] * dL_dM.col(k).dot(R.col(k));
      const M3<T> dL_dR = dL_dM * s.asDiagonal();
      // R(q̂) with q̂ = q / |q|: derivatives of the matrix entries by (w, x, y, z).
      const T nq = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
      const T w = q[0] / nq, x = q[1] / nq, y = q[2] / nq, z = q[3] / nq;
      M3<T> dw, dx, dy, dz;
      dw << 0, -2 * z, 2 * y, 2 * z, 0, -2 * x, -2 * y, 2 * x, 0;
      dx << 0, 2 * y, 2 * z, 2 * y, -4 * x, -2 * w, 2 * z, 2 * w, -4 * x;
      dy << -4 * y, 2 * x, 2 * w, 2 * x, 0, 2 * z, -2 * w, 2 * z, -4 * y;
      dz << -4 * z, -2 * w, 2 * x, 2 * w, -4 * z, 2 * y, 2 * x, 2 * y, 0;
      const Eigen::Matrix<T, 4, 1> gqh((dL_dR.cwiseProduct(dw)).sum(), (dL_dR.cwiseProduct(dx)).sum(),
                                       (dL_dR.cwiseProduct(dy)).sum(), (dL_dR.cwiseProduct(dz)).sum());
      const Eigen::Matrix<T, 4, 1> qh(w, x, y, z);
      const Eigen::Matrix<T, 4, 1> gq = (gqh - qh * qh.dot(gqh)) / nq;  // through the normalisation
      for (int k = 0; k < 4; ++k) gr.rotations[4 * i + k] = gq[k];
    }
  }
  return gr;
}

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

template <typename T>
std::vector<std::vector<std::uint8_t>> Rasterizer<T>::coverageViews(const GaussianParams<T>& g,
                                                                    const PinholeCamera& camera,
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
  const T fx = static_cast<T>(K.fx), fy = static_cast<T>(K.fy), cx = static_cast<T>(K.cx), cy = static_cast<T>(K.cy);
  const T near = static_cast<T>(config_.near_m), dil = static_cast<T>(config_.dilation_px2);
  const T ext = static_cast<T>(config_.sigma_extent);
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
  const T* smax = cache->smax.data();
  const T* pmin = cache->min_power.data();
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
  using Vis = CoverGaussian<T>;
  std::vector<Vis>& vis = scratch.vis;
  scratch.maybe.resize(n);
  // Raw pointers for the loops: a byte store through the vector could alias its own fields.
  std::uint8_t* const mb = scratch.maybe.data();
  std::vector<std::int32_t>& keep = scratch.keep;
  std::vector<std::uint32_t>& cand = scratch.cand;
  std::vector<T>& soa = scratch.soa;
  std::vector<std::int32_t>& rects = scratch.rects;
  const ScreenK SK{static_cast<float>(K.fx), static_cast<float>(K.fy),    static_cast<float>(K.cx),
                   static_cast<float>(K.cy), static_cast<float>(config_.dilation_px2), config_.sigma_extent,
                   K.tiles_x,                K.tiles_y};
  std::vector<std::uint32_t>& offsets = scratch.offsets;
  std::vector<std::uint32_t>& ids = scratch.ids;
  for (const Pose& pose : poses) {
    const Eigen::Matrix3d Rd = pose.linear().cast<double>().transpose();
    const M3<T> W = Rd.cast<T>();
    const T w00 = W(0, 0), w01 = W(0, 1), w02 = W(0, 2), w10 = W(1, 0), w11 = W(1, 1), w12 = W(1, 2),
            w20 = W(2, 0), w21 = W(2, 1), w22 = W(2, 2);
    // Pass 1 (vectorised): a footprint bound that can only over-estimate what pass 2 computes:
    // λmax(J V Jᵀ) ≤ trace ≤ smax² (f/z)² (1 + (x² + y²)/z²), so the tile rectangle of the
    // Gaussian lies inside mean ± 3·sqrt(that + dilation) (+1 px for the ceil).
    const T* D = d.data();
    const T fmax = std::max(fx, fy);
    const T wmax = static_cast<T>(K.tiles_x * kTileSize), hmax = static_cast<T>(K.tiles_y * kTileSize);
#pragma omp simd
    for (std::size_t i = 0; i < n; ++i) {
      const T m0 = D[3 * i], m1 = D[3 * i + 1], m2 = D[3 * i + 2];
      const T pz = w20 * m0 + w21 * m1 + w22 * m2;
      const T px = w00 * m0 + w01 * m1 + w02 * m2;
      const T py = w10 * m0 + w11 * m1 + w12 * m2;
      const T iz = T(1) / std::max(pz, near);
      const T u = fx * px * iz + cx, v = fy * py * iz + cy;
      const T sf = smax[i] * fmax * iz;
      const T r = ext * std::sqrt(sf * sf * (T(1) + (px * px + py * py) * iz * iz) + dil) + T(1);
      const bool in = (pz > near) & (u + r >= T(0)) & (u - r < wmax) & (v + r >= T(0)) & (v - r < hmax) &
                      (pmin[i] <= T(0));
      mb[i] = in ? 1 : 0;
    }
    // Pass 2: the EWA footprint of what may be visible (in lanes for isotropic maps).
    // Branch-free compaction (about a third pass; a branch here mispredicts).
    cand.resize(n + 1);
    std::size_t nc = 0;
    for (std::size_t i = 0; i < n; ++i) {
      cand[nc] = static_cast<std::uint32_t>(i);
      nc += mb[i];
    }
    cand.resize(nc);
    vis.resize(nc);
    keep.resize(nc);
    if (g.scale_dims == 1) {
      // Lanes write plain arrays (the Vis records are filled afterwards).
      // Inputs gathered first (the loop then reads contiguous arrays).
      soa.resize(14 * nc);
      rects.resize(4 * nc);
      T *smean = soa.data() /* [nc, 2] */, *sa = smean + 2 * nc /* [nc, 3] conic */, *scov = sa + 3 * nc /* [nc, 3] */;
      T* sey = scov + 3 * nc;
      T *g0 = sey + nc, *g1 = g0 + nc, *g2 = g1 + nc, *gs = g2 + nc, *gp = gs + nc;
      for (std::size_t k = 0; k < nc; ++k) {
        const std::size_t i = cand[k];
        g0[k] = D[3 * i];
        g1[k] = D[3 * i + 1];
        g2[k] = D[3 * i + 2];
        gs[k] = smax[i];
        gp[k] = pmin[i];
      }
      std::int32_t* rc = rects.data();
      std::int32_t* ko = keep.data();
#pragma omp simd
      for (std::size_t k = 0; k < nc; ++k) {
        const T m0 = g0[k], m1 = g1[k], m2 = g2[k];
        const T px = w00 * m0 + w01 * m1 + w02 * m2;
        const T py = w10 * m0 + w11 * m1 + w12 * m2;
        const T pz = w20 * m0 + w21 * m1 + w22 * m2;
        const T s = gs[k];
        ko[k] = screenTermsIso<T>(px, py, pz, s * s, SK, &smean[2 * k], &scov[3 * k], &sa[3 * k], &rc[4 * k]) ? 1 : 0;
        sey[k] = rowReachOfLog(scov[3 * k + 2], -gp[k]);
      }
      // The kept ones, in order, as records.
      std::size_t kept = 0;
      for (std::size_t k = 0; k < nc; ++k) {
        vis[kept] = Vis{smean[2 * k], smean[2 * k + 1], sa[3 * k], sa[3 * k + 1], sa[3 * k + 2], gp[k], sey[k],
                        {rc[4 * k], rc[4 * k + 1], rc[4 * k + 2], rc[4 * k + 3]}};
        kept += static_cast<std::size_t>(ko[k]);
      }
      vis.resize(kept);
    } else {
      for (std::size_t k = 0; k < cand.size(); ++k) {
        const std::size_t i = cand[k];
        keep[k] = 0;
        const V3<T> pc = W * V3<T>(d[3 * i], d[3 * i + 1], d[3 * i + 2]);
        const T iz = T(1) / pc.z();
        const T mx = fx * pc.x() * iz + cx, my = fy * pc.y() * iz + cy;
        T A, B, C;
        projectCov(g, i, W, fx * iz, -fx * pc.x() * iz * iz, fy * iz, -fy * pc.y() * iz * iz, A, B, C);
        A += dil;
        C += dil;
        const T det = A * C - B * B;
        if (!(det > T(0))) continue;
        const T mid = T(0.5) * (A + C);
        const double r = std::ceil(config_.sigma_extent *
                                   std::sqrt(static_cast<double>(mid + std::sqrt(std::max(T(0.1), mid * mid - det)))));
        vis[k] = Vis{mx, my, C / det, -B / det, A / det, pmin[i], rowReachOfLog(C, -pmin[i]), {0, 0, 0, 0}};
        keep[k] = tileRect(mx, my, r, K.tiles_x, K.tiles_y, vis[k].rect) ? 1 : 0;
      }
      std::size_t kept = 0;
      for (std::size_t k = 0; k < vis.size(); ++k) {
        if (keep[k]) vis[kept++] = vis[k];
      }
      vis.resize(kept);
    }
    // Bin (order within a tile does not matter for "any contributor").
    binByRect(
        vis.size(), [&vis](std::size_t k) { return vis[k].rect; }, vis.size(),
        [&vis](std::size_t k) { return vis[k].rect; }, [](std::size_t k) { return static_cast<std::uint32_t>(k); },
        tiles, K.tiles_x, offsets, ids);
    std::vector<std::uint8_t> covered(static_cast<std::size_t>(K.W) * K.H, 0);
    const std::vector<Vis>& vis_a = vis;
#pragma omp parallel for schedule(dynamic, 1) num_threads(threadsFor(config_))
    for (int tile = 0; tile < tiles; ++tile) {
      const int x0 = (tile % K.tiles_x) * kTileSize, y0 = (tile / K.tiles_x) * kTileSize;
      const int nx = std::min(kTileSize, K.W - x0), ny = std::min(kTileSize, K.H - y0);
      alignas(64) T open[kRow];
      coverTileAny<T>(vis_a.data(), ids.data() + offsets[tile], offsets[tile + 1] - offsets[tile], x0, y0, nx, ny,
                      open);
      for (int k = 0; k < kRow; ++k) {
        const int xx = k % kTileSize, yy = k / kTileSize;
        if (xx < nx && yy < ny) covered[static_cast<std::size_t>(y0 + yy) * K.W + x0 + xx] = open[k] == T(0);
      }
    }
    out.push_back(std::move(covered));
  }
  return out;
}

template <typename T>
RenderOutput<T> Rasterizer<T>::forwardReference(const GaussianParams<T>& g, const PinholeCamera& camera,
                                                const Pose& T_W_C) const {
  const CamT K = camOf(camera);
  RenderOutput<T> out;
  initRender(out, K.W, K.H);
  out.proj = project(g, camera, T_W_C, K.tiles_x, K.tiles_y);
  std::vector<std::uint32_t> order(g.n);
  std::iota(order.begin(), order.end(), 0u);
  std::sort(order.begin(), order.end(), depthOrder(out.proj));
  for (int y = 0; y < K.H; ++y) {
    for (int x = 0; x < K.W; ++x) {
      const int tx = x / kTileSize, ty = y / kTileSize;
      double Tr = 1, C[3] = {0, 0, 0}, D = 0, S = 0;
      std::uint32_t idx = 0, last = 0;
      for (std::uint32_t i : order) {
        const auto* r = &out.proj.tile_rect[4 * i];
        if (!(tx >= r[0] && tx < r[2] && ty >= r[1] && ty < r[3])) continue;
        ++idx;
        const double dx = x - static_cast<double>(out.proj.mean2d[2 * i]);
        const double dy = y - static_cast<double>(out.proj.mean2d[2 * i + 1]);
        const double power = -0.5 * (out.proj.conic[3 * i] * dx * dx + out.proj.conic[3 * i + 2] * dy * dy) -
                             out.proj.conic[3 * i + 1] * dx * dy;
        // (A power above 0 comes from rounding only, the conic being positive definite. The
        // reference 3DGS rasteriser skips such a pixel; here, as in the kernels, it is used as it
        // is: the same rule up to rounding, and the kernels need no compare for it.)
        const double alpha = std::min(config_.alpha_max, out.proj.opacity[i] * std::exp(power));
        if (alpha < config_.alpha_min) continue;
        const double test_T = Tr * (1 - alpha);
        if (test_T < config_.t_min) break;
        for (int c = 0; c < 3; ++c) C[c] += g.rgb[3 * i + c] * alpha * Tr;
        D += out.proj.p_C[3 * i + 2] * alpha * Tr;
        S += alpha * Tr;
        Tr = test_T;
        last = idx;
      }
      const std::size_t pi = static_cast<std::size_t>(y) * K.W + x;
      for (int c = 0; c < 3; ++c) out.color[3 * pi + c] = static_cast<T>(C[c]);
      out.depth[pi] = static_cast<T>(D);
      out.silhouette[pi] = static_cast<T>(S);
      out.final_T[pi] = static_cast<T>(Tr);
      out.n_contrib[pi] = last;
    }
  }
  return out;
}

template class Rasterizer<float>;
template class Rasterizer<double>;

}  // namespace occamview
