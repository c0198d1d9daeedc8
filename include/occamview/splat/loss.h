#pragma once
// The SplaTAM mapping loss (docs/backbone.md §2) and its gradient with respect to the rendered images:
//   L = w_color · [(1 − λ) · L1(rgb) + λ · (1 − SSIM(rgb))] + w_depth · mean_{D>0} |D − D̂|
// with w_color 0.5, λ 0.2, w_depth 1.0. L1 and SSIM cover the whole image (3 channels); SSIM uses
// an 11x11 Gaussian window (σ 1.5, normalised), zero padding to the same size, C1 = 0.01²,
// C2 = 0.03² (SplaTAM's calc_ssim). Templated for the double-precision gradient tests.

#include <vector>

namespace occamview {

struct LossWeights {
  double color = 0.5;
  double ssim_lambda = 0.2;
  double depth = 1.0;
};

template <typename T>
struct LossResult {
  T total = 0, l1_color = 0, ssim = 0, l1_depth = 0;
  std::vector<T> d_color;  ///< [H, W, 3] dL/d rendered colour
  std::vector<T> d_depth;  ///< [H, W]    dL/d rendered depth
};

/// Mean SSIM over H x W x 3 of two colour images in [0, 1] (row-major, channels last), and, when
/// grad is given, d(mean SSIM)/d(x) (same layout). `threads` OpenMP threads (0 = the OpenMP
/// default); the result does not depend on it.
template <typename T>
T ssim(const std::vector<T>& x, const std::vector<T>& y, int width, int height, std::vector<T>* grad = nullptr, int threads = 0);

/// The loss of one rendered frame against the ground truth. gt_depth 0 = invalid (masked).
template <typename T>
LossResult<T> mappingLoss(const std::vector<T>& color, const std::vector<T>& depth, const std::vector<T>& gt_color,
                          const std::vector<T>& gt_depth, int width, int height, const LossWeights& w = {}, int threads = 0);
/// The same into `out`, whose image buffers are reused (the mapper's iterations allocate nothing).
template <typename T>
void mappingLoss(const std::vector<T>& color, const std::vector<T>& depth, const std::vector<T>& gt_color,
                 const std::vector<T>& gt_depth, int width, int height, const LossWeights& w, int threads, LossResult<T>& out);

#define OCCAMVIEW_LOSS_EXTERN(T)                                                                                    \
  extern template T ssim<T>(const std::vector<T>&, const std::vector<T>&, int, int, std::vector<T>*, int);          \
  extern template void mappingLoss<T>(const std::vector<T>&, const std::vector<T>&, const std::vector<T>&,          \
                                      const std::vector<T>&, int, int, const LossWeights&, int, LossResult<T>&);    \
  extern template LossResult<T> mappingLoss<T>(const std::vector<T>&, const std::vector<T>&, const std::vector<T>&, \
                                               const std::vector<T>&, int, int, const LossWeights&, int);
OCCAMVIEW_LOSS_EXTERN(float)
OCCAMVIEW_LOSS_EXTERN(double)
#undef OCCAMVIEW_LOSS_EXTERN

}  // namespace occamview
