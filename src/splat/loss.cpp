#include "occamview/splat/loss.h"

#include <algorithm>
#include <array>
#include <cmath>

#include "occamview/core/error.h"
#include "occamview/core/lanes.h"
#include "occamview/core/threads.h"

namespace occamview {

namespace {

constexpr int kWin = 11, kHalf = 5;

std::array<double, kWin> gaussianWindow() {
  std::array<double, kWin> w{};
  double s = 0;
  for (int i = 0; i < kWin; ++i) {
    w[i] = std::exp(-((i - kHalf) * (i - kHalf)) / (2.0 * 1.5 * 1.5));
    s += w[i];
  }
  for (auto& v : w) v /= s;
  return w;
}

// Same-size separable convolution with the symmetric window and zero padding, as two passes; each
// output is the window's taps summed in order from 0 (k = 0 … 10), a product and an add per tap
// (the order every version of this loss has used, so the values do not depend on the layout).
// The sums run in registers, two vectors of kLanes outputs at a time (two independent chains of
// adds, the weights broadcast once), then one vector, then the remainder one by one.
template <typename T>
constexpr int kLanes = 32 / static_cast<int>(sizeof(T));

template <typename T>
using BlurLanes = simd::Lanes<T, kLanes<T>>;

// The window's weights, each broadcast to a vector (lane 0: the weight itself, for the scalar
// remainder).
template <typename T>
struct WindowLanes {
  typename BlurLanes<T>::V w[kWin];
  [[gnu::always_inline]] explicit WindowLanes(const T* weights) {
    for (int k = 0; k < kWin; ++k) w[k] = typename BlurLanes<T>::V{} + weights[k];
  }
  [[gnu::always_inline]] T scalar(int k) const { return w[k][0]; }
};

// Σ_k w[k] · load(k, v) over the taps k in [k0, k1] of the window (the order of the sums above),
// for the two output vectors v = 0, 1 at once; load(k, v) is tap k's input vector for output v.
template <typename T, typename Load>
[[gnu::always_inline]] inline void tapPair(const WindowLanes<T>& wl, int k0, int k1, Load load, typename BlurLanes<T>::V& a0,
                                           typename BlurLanes<T>::V& a1) {
  a0 = typename BlurLanes<T>::V{};
  a1 = a0;
#pragma GCC unroll 11
  for (int k = k0; k <= k1; ++k) {
    a0 += wl.w[k] * load(k, 0);
    a1 += wl.w[k] * load(k, 1);
  }
}

// The horizontal pass of one row: `in` read with `stride` (3 for a channel of an RGB image),
// copied into the zero-padded `pad` (kWin − 1 more than the row), written densely to `out`.
template <typename T>
[[gnu::always_inline]] inline void blurRow(const T* in, int stride, int W, const WindowLanes<T>& wl, T* pad, T* out) {
  using Ln = BlurLanes<T>;
  constexpr int L = kLanes<T>;
  for (int x = 0; x < W; ++x) pad[x + kHalf] = in[static_cast<std::size_t>(x) * stride];
  int x = 0;
  for (; x + 2 * L <= W; x += 2 * L) {
    typename Ln::V a0, a1;
    tapPair<T>(
        wl, 0, kWin - 1, [&](int k, int v) { return Ln::load(pad + x + v * L + k); }, a0, a1);
    Ln::store(out + x, a0);
    Ln::store(out + x + L, a1);
  }
  for (; x + L <= W; x += L) {
    typename Ln::V acc{};
    for (int k = 0; k < kWin; ++k) acc += wl.w[k] * Ln::load(pad + x + k);
    Ln::store(out + x, acc);
  }
  for (; x < W; ++x) {
    T acc = 0;
    for (int k = 0; k < kWin; ++k) acc += wl.scalar(k) * pad[x + k];
    out[x] = acc;
  }
}

// The vertical pass for output row y of a plane of H rows (W a row) into `out` (row y). Rows with
// all eleven taps inside the plane (all but five at each end) take a loop of fixed length, which
// the compiler unrolls; the sums are the same either way.
template <typename T>
[[gnu::always_inline]] inline void blurColumn(const T* plane, int W, int H, int y, const WindowLanes<T>& wl, T* out) {
  using Ln = BlurLanes<T>;
  constexpr int L = kLanes<T>;
  const int k0 = std::max(-kHalf, -y), k1 = std::min(kHalf, H - 1 - y);
  const T* src = plane + static_cast<std::size_t>(y) * W;
  int x = 0;
  for (; x + 2 * L <= W; x += 2 * L) {
    typename Ln::V a0, a1;
    const auto load = [&](int k, int v) { return Ln::load(src + static_cast<std::ptrdiff_t>(k - kHalf) * W + x + v * L); };
    if (k0 == -kHalf && k1 == kHalf)
      tapPair<T>(wl, 0, kWin - 1, load, a0, a1);
    else
      tapPair<T>(wl, k0 + kHalf, k1 + kHalf, load, a0, a1);
    Ln::store(out + x, a0);
    Ln::store(out + x + L, a1);
  }
  for (; x + L <= W; x += L) {
    typename Ln::V acc{};
    for (int k = k0; k <= k1; ++k) acc += wl.w[k + kHalf] * Ln::load(src + static_cast<std::ptrdiff_t>(k) * W + x);
    Ln::store(out + x, acc);
  }
  for (; x < W; ++x) {
    T acc = 0;
    for (int k = k0; k <= k1; ++k) acc += wl.scalar(k + kHalf) * src[static_cast<std::ptrdiff_t>(k) * W + x];
    out[x] = acc;
  }
}

// Row `row` of `count` planes (n values apart) through the vertical pass, into consecutive rows of `out`.
template <typename T>
void blurColumns(const T* planes, int count, std::size_t n, int W, int H, int row, const WindowLanes<T>& wl, T* out) {
  for (int q = 0; q < count; ++q) blurColumn(planes + q * n, W, H, row, wl, out + static_cast<std::size_t>(q) * W);
}

template <typename T>
std::array<T, kWin> windowOf() {
  static const std::array<double, kWin> wd = gaussianWindow();
  std::array<T, kWin> w{};
  for (int k = 0; k < kWin; ++k) w[k] = static_cast<T>(wd[k]);
  return w;
}

// Working planes of one SSIM evaluation, kept between calls by the calling thread.
template <typename T>
struct SsimPlanes {
  std::vector<T> h;   // [3 channels][5 moments: x, y, x², y², xy][H][W], horizontally blurred
  std::vector<T> g;   // [3][3 partials][H][W]: each pixel's partials by the blurred moments of x
  std::vector<T> gh;  // g horizontally blurred (a plane of its own: writing it into h measured slower)
  std::vector<T> s;   // [3][H][W] per-pixel SSIM
};

}  // namespace

template <typename T>
T ssim(const std::vector<T>& x, const std::vector<T>& y, int W, int H, std::vector<T>* grad, int threads) {
  const std::size_t n = static_cast<std::size_t>(W) * H;
  if (x.size() != 3 * n || y.size() != 3 * n) throw ConfigError("ssim: images must be W x H x 3");
  const T C1 = T(0.01 * 0.01), C2 = T(0.03 * 0.03);
  const std::array<T, kWin> win = windowOf<T>();
  const T* w = win.data();
  if (grad) grad->resize(3 * n);
  const T inv = T(1) / static_cast<T>(3 * n);
  thread_local SsimPlanes<T> planes;  // the caller's thread; OpenMP workers use the pointers
  planes.h.resize(15 * n);
  planes.s.resize(3 * n);
  if (grad) {
    planes.g.resize(9 * n);
    planes.gh.resize(9 * n);
  }
  T *hp = planes.h.data(), *sp = planes.s.data(), *gp = planes.g.data(), *ghp = planes.gh.data();
  const int nth = resolveThreads(threads);
  // Every output element is computed by the same operations whichever thread does it, so the
  // result does not depend on the thread count.
#pragma omp parallel num_threads(nth)
  {
    std::vector<T> pad(static_cast<std::size_t>(W) + 2 * kHalf, T(0)), sq(static_cast<std::size_t>(W) * 3);
    const WindowLanes<T> wl(w);
    // Horizontal pass of the five moments of each channel.
#pragma omp for schedule(static)
    for (int r = 0; r < 3 * H; ++r) {
      const int ch = r / H, row = r % H;
      const std::size_t o = static_cast<std::size_t>(row) * W;
      const T* xr = x.data() + 3 * o + ch;
      const T* yr = y.data() + 3 * o + ch;
      T* xx = sq.data();
      T* yy = xx + W;
      T* xy = yy + W;
      for (int c = 0; c < W; ++c) {
        const T a = xr[3 * c], b = yr[3 * c];
        xx[c] = a * a;
        yy[c] = b * b;
        xy[c] = a * b;
      }
      T* h = hp + 5 * n * ch + o;
      blurRow(xr, 3, W, wl, pad.data(), h);
      blurRow(yr, 3, W, wl, pad.data(), h + n);
      blurRow(xx, 1, W, wl, pad.data(), h + 2 * n);
      blurRow(yy, 1, W, wl, pad.data(), h + 3 * n);
      blurRow(xy, 1, W, wl, pad.data(), h + 4 * n);
    }
    // Vertical pass, then each pixel's SSIM and its partials by the blurred moments of x.
    std::vector<T> m(5 * static_cast<std::size_t>(W));
#pragma omp for schedule(static)
    for (int r = 0; r < 3 * H; ++r) {
      const int ch = r / H, row = r % H;
      const std::size_t o = static_cast<std::size_t>(row) * W;
      blurColumns(hp + 5 * n * ch, 5, n, W, H, row, wl, m.data());
      const T *mx = m.data(), *my = mx + W, *mxx = my + W, *myy = mxx + W, *mxy = myy + W;
      T* s_out = sp + n * ch + o;
      T *ga = gp + 3 * n * ch + o, *gb = ga + n, *gc = gb + n;
#pragma omp simd
      for (int c = 0; c < W; ++c) {
        const T ux = mx[c], uy = my[c];
        const T sx = mxx[c] - ux * ux, sy = myy[c] - uy * uy, sxy = mxy[c] - ux * uy;
        const T N1 = 2 * ux * uy + C1, N2 = 2 * sxy + C2, D1 = ux * ux + uy * uy + C1, D2 = sx + sy + C2;
        const T s = (N1 * N2) / (D1 * D2);
        s_out[c] = s;
        if (grad) {
          ga[c] = inv * ((2 * uy * (N2 - N1)) / (D1 * D2) - 2 * ux * s * (T(1) / D1 - T(1) / D2));
          gb[c] = inv * (-s / D2);
          gc[c] = inv * (2 * N1 / (D1 * D2));
        }
      }
    }
    if (grad) {
      // The adjoint of the zero-padded symmetric blur is the same blur.
#pragma omp for schedule(static)
      for (int r = 0; r < 9 * H; ++r) {
        const std::size_t plane = static_cast<std::size_t>(r / H), o = static_cast<std::size_t>(r % H) * W;
        blurRow(gp + plane * n + o, 1, W, wl, pad.data(), ghp + plane * n + o);
      }
#pragma omp for schedule(static)
      for (int r = 0; r < 3 * H; ++r) {
        const int ch = r / H;
        const std::size_t o = static_cast<std::size_t>(r % H) * W;
        blurColumns(ghp + 3 * n * ch, 3, n, W, H, r % H, wl, m.data());
        const T *ba = m.data(), *bb = ba + W, *bc = bb + W;
        const T* xr = x.data() + 3 * o + ch;
        const T* yr = y.data() + 3 * o + ch;
        T* out = grad->data() + 3 * o + ch;
        for (int c = 0; c < W; ++c) out[3 * c] = ba[c] + 2 * xr[3 * c] * bb[c] + yr[3 * c] * bc[c];
      }
    }
  }
  // The channels' totals in pixel order, summed in channel order (deterministic).
  T totals[3] = {0, 0, 0};
  for (std::size_t i = 0; i < n; ++i) {
    totals[0] += sp[i];
    totals[1] += sp[n + i];
    totals[2] += sp[2 * n + i];
  }
  return (totals[0] + totals[1] + totals[2]) * inv;
}

namespace {

// The depth term: its L1 over the pixels with a measured depth (gt_depth > 0) into r.l1_depth, and
// its gradient (weight wd) into r.d_depth.
template <typename T>
void depthL1(const std::vector<T>& depth, const std::vector<T>& gt_depth, T wd, LossResult<T>& r) {
  const std::size_t n = depth.size();
  std::size_t valid = 0;
  for (std::size_t i = 0; i < n; ++i) valid += gt_depth[i] > 0;
  r.l1_depth = 0;
  if (valid == 0) {
    std::fill(r.d_depth.begin(), r.d_depth.end(), T(0));
    return;
  }
  T l1d = 0;
  for (std::size_t i = 0; i < n; ++i) {
    if (gt_depth[i] > 0) l1d += std::abs(depth[i] - gt_depth[i]);
  }
  const T nv = static_cast<T>(valid);
#pragma omp simd
  for (std::size_t i = 0; i < n; ++i) {
    const T d = depth[i] - gt_depth[i];
    r.d_depth[i] = gt_depth[i] > 0 ? wd * (d > 0 ? T(1) : d < 0 ? T(-1) : T(0)) / nv : T(0);
  }
  r.l1_depth = l1d / nv;
}

}  // namespace

template <typename T>
void mappingLoss(const std::vector<T>& color, const std::vector<T>& depth, const std::vector<T>& gt_color,
                 const std::vector<T>& gt_depth, int W, int H, const LossWeights& w, int threads, LossResult<T>& r) {
  const std::size_t n = static_cast<std::size_t>(W) * H;
  if (color.size() != 3 * n || gt_color.size() != 3 * n || depth.size() != n || gt_depth.size() != n) {
    throw ConfigError("mappingLoss: image sizes do not match " + std::to_string(W) + "x" + std::to_string(H));
  }
  r.d_color.resize(3 * n);
  r.d_depth.resize(n);
  const T wl1 = static_cast<T>(w.color * (1 - w.ssim_lambda)), wss = static_cast<T>(w.color * w.ssim_lambda);
  const T n3 = static_cast<T>(3 * n);
  thread_local std::vector<T> gs;
  r.ssim = ssim(color, gt_color, W, H, &gs, threads);
  const T* const d_ssim = gs.data();  // (the caller's thread_local; the workers use the pointer)
  // The two L1 sums are chains of adds in pixel order (their values must not depend on the thread
  // count): one thread sums the colour while another does the depth, then all write d_color.
#pragma omp parallel num_threads(resolveThreads(threads))
  {
#pragma omp single nowait
    {
      T l1 = 0;
      for (std::size_t i = 0; i < 3 * n; ++i) l1 += std::abs(color[i] - gt_color[i]);
      r.l1_color = l1 / n3;
    }
#pragma omp single nowait
    depthL1(depth, gt_depth, static_cast<T>(w.depth), r);
#pragma omp for simd schedule(static)
    for (std::size_t i = 0; i < 3 * n; ++i) {
      const T d = color[i] - gt_color[i];
      r.d_color[i] = wl1 * (d > 0 ? T(1) : d < 0 ? T(-1) : T(0)) / n3 - wss * d_ssim[i];
    }
  }
  r.total = wl1 * r.l1_color + wss * (T(1) - r.ssim) + static_cast<T>(w.depth) * r.l1_depth;
}

template <typename T>
LossResult<T> mappingLoss(const std::vector<T>& color, const std::vector<T>& depth, const std::vector<T>& gt_color,
                          const std::vector<T>& gt_depth, int W, int H, const LossWeights& w, int threads) {
  LossResult<T> r;
  mappingLoss(color, depth, gt_color, gt_depth, W, H, w, threads, r);
  return r;
}

#define OCCAMVIEW_LOSS(T)                                                                                                       \
  template T ssim<T>(const std::vector<T>&, const std::vector<T>&, int, int, std::vector<T>*, int);                             \
  template void mappingLoss<T>(const std::vector<T>&, const std::vector<T>&, const std::vector<T>&, const std::vector<T>&, int, \
                               int, const LossWeights&, int, LossResult<T>&);                                                   \
  template LossResult<T> mappingLoss<T>(const std::vector<T>&, const std::vector<T>&, const std::vector<T>&,                    \
                                        const std::vector<T>&, int, int, const LossWeights&, int);
OCCAMVIEW_LOSS(float)
OCCAMVIEW_LOSS(double)
#undef OCCAMVIEW_LOSS

}  // namespace occamview
