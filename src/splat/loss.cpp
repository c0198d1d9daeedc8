#include "occamview/splat/loss.h"

#include <array>
#include <cmath>

#include "occamview/core/error.h"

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

// Same-size separable convolution with the symmetric window, zero padding; one channel read with
// `stride` (3 for a channel of an RGB image), written densely. Rows are copied into a zero-padded
// buffer so both passes are plain multiply-adds over contiguous x (they vectorise).
template <typename T>
void blur(const T* in, T* out, int W, int H, int stride, std::vector<T>& tmp) {
  static const std::array<double, kWin> wd = gaussianWindow();
  T w[kWin];
  for (int k = 0; k < kWin; ++k) w[k] = static_cast<T>(wd[k]);
  tmp.assign(static_cast<std::size_t>(W) * H, T(0));
  std::vector<T> pad(static_cast<std::size_t>(W) + 2 * kHalf, T(0));
  for (int y = 0; y < H; ++y) {
    for (int x = 0; x < W; ++x) pad[x + kHalf] = in[(static_cast<std::size_t>(y) * W + x) * stride];
    T* row = &tmp[static_cast<std::size_t>(y) * W];
    for (int k = 0; k < kWin; ++k) {
      const T wk = w[k];
      const T* src = pad.data() + k;
#pragma omp simd
      for (int x = 0; x < W; ++x) row[x] += wk * src[x];
    }
  }
  for (int y = 0; y < H; ++y) {
    T* row = out + static_cast<std::size_t>(y) * W;
    for (int x = 0; x < W; ++x) row[x] = T(0);
    for (int k = -kHalf; k <= kHalf; ++k) {
      const int yy = y + k;
      if (yy < 0 || yy >= H) continue;
      const T wk = w[k + kHalf];
      const T* src = &tmp[static_cast<std::size_t>(yy) * W];
#pragma omp simd
      for (int x = 0; x < W; ++x) row[x] += wk * src[x];
    }
  }
}

}  // namespace

template <typename T>
T ssim(const std::vector<T>& x, const std::vector<T>& y, int W, int H, std::vector<T>* grad) {
  const std::size_t n = static_cast<std::size_t>(W) * H;
  if (x.size() != 3 * n || y.size() != 3 * n) throw ConfigError("ssim: images must be W x H x 3");
  const T C1 = T(0.01 * 0.01), C2 = T(0.03 * 0.03);
  if (grad) grad->assign(3 * n, T(0));
  T totals[3] = {0, 0, 0};
  const T inv = T(1) / static_cast<T>(3 * n);
  // Channels are independent; their totals are summed in channel order (deterministic).
#pragma omp parallel for schedule(static, 1) num_threads(3)
  for (int ch = 0; ch < 3; ++ch) {
    std::vector<T> mx(n), my(n), mxx(n), myy(n), mxy(n), xx(n), yy(n), xy(n), tmp;
    std::vector<T> ga(n), gb(n), gc(n), ba(n), bb(n), bc(n);
    T& total = totals[ch];
    for (std::size_t i = 0; i < n; ++i) {
      const T a = x[3 * i + ch], b = y[3 * i + ch];
      xx[i] = a * a;
      yy[i] = b * b;
      xy[i] = a * b;
    }
    blur(x.data() + ch, mx.data(), W, H, 3, tmp);
    blur(y.data() + ch, my.data(), W, H, 3, tmp);
    blur(xx.data(), mxx.data(), W, H, 1, tmp);
    blur(yy.data(), myy.data(), W, H, 1, tmp);
    blur(xy.data(), mxy.data(), W, H, 1, tmp);
    for (std::size_t i = 0; i < n; ++i) {
      const T ux = mx[i], uy = my[i];
      const T sx = mxx[i] - ux * ux, sy = myy[i] - uy * uy, sxy = mxy[i] - ux * uy;
      const T N1 = 2 * ux * uy + C1, N2 = 2 * sxy + C2, D1 = ux * ux + uy * uy + C1, D2 = sx + sy + C2;
      const T s = (N1 * N2) / (D1 * D2);
      total += s;
      if (grad) {
        // Partials of this pixel's SSIM by the blurred moments of x: G*x, G*x², G*xy.
        ga[i] = inv * ((2 * uy * (N2 - N1)) / (D1 * D2) - 2 * ux * s * (T(1) / D1 - T(1) / D2));
        gb[i] = inv * (-s / D2);
        gc[i] = inv * (2 * N1 / (D1 * D2));
      }
    }
    if (grad) {
      // The adjoint of the zero-padded symmetric blur is the same blur.
      blur(ga.data(), ba.data(), W, H, 1, tmp);
      blur(gb.data(), bb.data(), W, H, 1, tmp);
      blur(gc.data(), bc.data(), W, H, 1, tmp);
      for (std::size_t i = 0; i < n; ++i) {
        (*grad)[3 * i + ch] = ba[i] + 2 * x[3 * i + ch] * bb[i] + y[3 * i + ch] * bc[i];
      }
    }
  }
  return (totals[0] + totals[1] + totals[2]) * inv;
}

template <typename T>
LossResult<T> mappingLoss(const std::vector<T>& color, const std::vector<T>& depth, const std::vector<T>& gt_color,
                          const std::vector<T>& gt_depth, int W, int H, const LossWeights& w) {
  const std::size_t n = static_cast<std::size_t>(W) * H;
  if (color.size() != 3 * n || gt_color.size() != 3 * n || depth.size() != n || gt_depth.size() != n) {
    throw ConfigError("mappingLoss: image sizes do not match " + std::to_string(W) + "x" + std::to_string(H));
  }
  LossResult<T> r;
  r.d_color.assign(3 * n, T(0));
  r.d_depth.assign(n, T(0));
  const T wl1 = static_cast<T>(w.color * (1 - w.ssim_lambda)), wss = static_cast<T>(w.color * w.ssim_lambda);
  T l1 = 0;
  for (std::size_t i = 0; i < 3 * n; ++i) {
    const T d = color[i] - gt_color[i];
    l1 += std::abs(d);
    r.d_color[i] = wl1 * (d > 0 ? T(1) : d < 0 ? T(-1) : T(0)) / static_cast<T>(3 * n);
  }
  r.l1_color = l1 / static_cast<T>(3 * n);
  std::vector<T> gs;
  r.ssim = ssim(color, gt_color, W, H, &gs);
  for (std::size_t i = 0; i < 3 * n; ++i) r.d_color[i] -= wss * gs[i];
  std::size_t valid = 0;
  for (std::size_t i = 0; i < n; ++i) valid += gt_depth[i] > 0;
  T l1d = 0;
  if (valid > 0) {
    for (std::size_t i = 0; i < n; ++i) {
      if (!(gt_depth[i] > 0)) continue;
      const T d = depth[i] - gt_depth[i];
      l1d += std::abs(d);
      r.d_depth[i] = static_cast<T>(w.depth) * (d > 0 ? T(1) : d < 0 ? T(-1) : T(0)) / static_cast<T>(valid);
    }
    r.l1_depth = l1d / static_cast<T>(valid);
  }
  r.total = wl1 * r.l1_color + wss * (T(1) - r.ssim) + static_cast<T>(w.depth) * r.l1_depth;
  return r;
}

template float ssim<float>(const std::vector<float>&, const std::vector<float>&, int, int, std::vector<float>*);
template double ssim<double>(const std::vector<double>&, const std::vector<double>&, int, int, std::vector<double>*);
template LossResult<float> mappingLoss<float>(const std::vector<float>&, const std::vector<float>&, const std::vector<float>&,
                                              const std::vector<float>&, int, int, const LossWeights&);
template LossResult<double> mappingLoss<double>(const std::vector<double>&, const std::vector<double>&,
                                                const std::vector<double>&, const std::vector<double>&, int, int,
                                                const LossWeights&);

}  // namespace occamview
