#pragma once
// CPU tile rasteriser for 3D Gaussians: EWA projection, 16x16 tiles, per-tile depth order,
// front-to-back compositing with the SplaTAM constants (docs/backbone.md §2), the analytic backward
// pass, and a cheap coverage mode for scoring candidate views.
//
// Every kernel is a template on the scalar type: float for speed, double for the gradient tests.
// Results are deterministic at any thread count: tiles are independent in the forward pass, and
// the backward pass writes one gradient record per (tile, Gaussian) pair, reduced in tile order.

#include <cstdint>
#include <string>
#include <vector>

#include "occamview/core/camera.h"
#include "occamview/core/pose.h"
#include "occamview/core/simd.h"

namespace occamview {

struct RasterConfig {
  double near_m = 0.2;           ///< Gaussians with view z <= near are culled
  double alpha_max = 0.99;       ///< α = min(alpha_max, o·G)
  double alpha_min = 1.0 / 255;  ///< skip α below this
  double t_min = 1e-4;           ///< stop compositing a pixel once T would fall below this
  double sigma_extent = 3.0;     ///< footprint radius in standard deviations (tile assignment)
  /// Added to the 2D covariance diagonal (px²): the EWA low-pass filter of the reference 3DGS
  /// rasteriser SplaTAM uses, which keeps sub-pixel Gaussians from aliasing.
  double dilation_px2 = 0.3;
  int num_threads = 0;  ///< OpenMP threads; 0 = the OpenMP default
  /// ConfigError naming `prefix` + the field and its value unless 0 < alpha_max ≤ 1,
  /// 0 ≤ alpha_min ≤ alpha_max, 0 ≤ t_min < 1, near_m > 0, sigma_extent > 0, dilation_px2 ≥ 0 and
  /// num_threads ≥ 0. (The kernels compare α with alpha_min as bit patterns, valid for alpha_min ≥ 0.)
  void validate(const std::string& prefix = "raster.") const;
};

constexpr int kTileSize = 16;
/// Pixels of a tile row one vector of the float backward pass holds: it skips a vector whose
/// columns an entry cannot reach (Projection::col_reach).
constexpr int kBackwardLanes = 8;

// The float pixel kernels run at simdLevel() (core/simd.h); the double kernels are plain code.

/// Read-only view of Gaussian parameters (shapes as in GaussianMap).
template <typename T>
struct GaussianParams {
  const T* means = nullptr;           ///< [N, 3]
  const T* log_scales = nullptr;      ///< [N, scale_dims]
  int scale_dims = 1;                 ///< 1 (isotropic) or 3
  const T* rotations = nullptr;       ///< [N, 4] (w, x, y, z), or nullptr when isotropic
  const T* opacity_logits = nullptr;  ///< [N]
  const T* rgb = nullptr;             ///< [N, 3]
  std::size_t n = 0;
};

/// Per-Gaussian projection, kept for the backward pass.
template <typename T>
struct Projection {
  std::vector<T> p_C;      ///< [N, 3] camera-frame centre
  std::vector<T> mean2d;   ///< [N, 2] pixels
  std::vector<T> cov2d;    ///< [N, 3] (A, B, C) incl. dilation
  std::vector<T> conic;    ///< [N, 3] (a, b, c) = inverse of cov2d
  std::vector<T> opacity;  ///< [N] sigmoid(logit)
  /// [N] log2(opacity): the kernels compute α = min(alpha_max, 2^(power·log2 e + log2 o)), one
  /// multiply per pixel less than o·2^(power·log2 e).
  std::vector<T> log2_opacity;
  std::vector<std::int32_t> tile_rect;  ///< [N, 4] x0, y0, x1, y1 (end exclusive); x0 == x1 when culled
  /// [N] pixel rows the Gaussian can contribute to (α ≥ alpha_min): |y − mean_y| ≤ this, with a
  /// margin for rounding (+inf when alpha_min = 0, < 0 when never). The pixel loops skip the rest.
  std::vector<T> row_reach;
  /// [N] the same for pixel columns: |x − mean_x| ≤ this (from the covariance's xx term as
  /// row_reach from its yy term). The backward pass skips the vectors of a tile row outside it.
  std::vector<T> col_reach;
  /// [N] the exact tile test: which tiles of a rectangle of at most 2 × 2 tiles the α_min region
  /// reaches (bit dy·2 + dx for tile (x0 + dx, y0 + dy)); the binning lists a Gaussian only there.
  std::vector<std::int32_t> tile_mask;
};

template <typename T>
struct RenderOutput {
  int width = 0, height = 0;
  std::vector<T> color;                  ///< [H, W, 3]
  std::vector<T> depth;                  ///< [H, W] D̂ = Σ z α T (not normalised)
  std::vector<T> silhouette;             ///< [H, W] S = Σ α T (the tiled pass writes 1 − final_T, equal to it)
  std::vector<T> final_T;                ///< [H, W]
  std::vector<std::uint32_t> n_contrib;  ///< [H, W] entries of the tile list up to the last contributor
  Projection<T> proj;
  std::vector<std::uint32_t> tile_offsets;  ///< [tiles + 1]
  std::vector<std::uint32_t> tile_ids;      ///< Gaussian ids by tile, front to back
  /// Gaussian-pixel pairs whose power was computed: the pixel still compositing and its row
  /// within the entry's row_reach.
  std::uint64_t pairs_evaluated = 0;
  /// Pairs of a still compositing pixel and any entry of its tile list, the row bound ignored:
  /// what the same loop evaluates without it (for comparing per-pair costs with such kernels).
  std::uint64_t pairs_listed = 0;
};

template <typename T>
struct GaussianGrads {
  std::vector<T> means, log_scales, rotations, opacity_logits, rgb;  ///< shapes as the params
};

/// The per-Gaussian terms of the coverage test that depend on the map only: the largest scale and
/// the power threshold ln(alpha_min / opacity), +inf for a Gaussian that never reaches alpha_min.
/// Compute once per map state and reuse for every candidate view scored against it.
template <typename T>
struct CoverageCache {
  std::vector<T> smax, min_power;
};

template <typename T>
class Rasterizer {
 public:
  explicit Rasterizer(RasterConfig config = {}) : config_(config) { config_.validate(); }

  /// Renders at T_W_C (camera-to-world, OpenCV axes) with `camera`.
  RenderOutput<T> forward(const GaussianParams<T>& g, const PinholeCamera& camera, const Pose& T_W_C) const;
  /// The same into `out`, reusing its buffers (an optimisation loop allocates and clears nothing
  /// per iteration); every field is overwritten.
  void forward(const GaussianParams<T>& g, const PinholeCamera& camera, const Pose& T_W_C, RenderOutput<T>& out) const;

  /// Gradients of a loss with respect to every parameter, given dL/dcolor [H,W,3], dL/ddepth and
  /// dL/dsilhouette [H,W] (either of the last two may be empty = zero). `fwd` must come from
  /// forward() with the same inputs. The pair counts are RenderOutput's for this pass, which
  /// visits each pixel for the entries before its last contributor (listed = Σ n_contrib).
  GaussianGrads<T> backward(const GaussianParams<T>& g, const PinholeCamera& camera, const Pose& T_W_C,
                            const RenderOutput<T>& fwd, const std::vector<T>& dL_dcolor, const std::vector<T>& dL_ddepth,
                            const std::vector<T>& dL_dsil, std::uint64_t* pairs_evaluated = nullptr,
                            std::uint64_t* pairs_listed = nullptr) const;
  /// The same into `out`, reusing its buffers; every gradient is overwritten.
  void backward(const GaussianParams<T>& g, const PinholeCamera& camera, const Pose& T_W_C, const RenderOutput<T>& fwd,
                const std::vector<T>& dL_dcolor, const std::vector<T>& dL_ddepth, const std::vector<T>& dL_dsil,
                GaussianGrads<T>& out, std::uint64_t* pairs_evaluated = nullptr, std::uint64_t* pairs_listed = nullptr) const;

  /// Coverage only: covered[pixel] = 1 when any Gaussian contributes (α ≥ alpha_min) there; a
  /// pixel stops at its first contributor. Equals forward()'s n_contrib > 0.
  std::vector<std::uint8_t> coverage(const GaussianParams<T>& g, const PinholeCamera& camera, const Pose& T_W_C) const;
  /// Coverage of several views from one position (a candidate's view directions): the
  /// per-Gaussian terms that do not depend on the rotation (offset to the centre, scale, opacity
  /// threshold) are computed once. Throws ConfigError when the positions differ.
  std::vector<std::vector<std::uint8_t>> coverageViews(const GaussianParams<T>& g, const PinholeCamera& camera,
                                                       const std::vector<Pose>& poses,
                                                       const CoverageCache<T>* cache = nullptr) const;
  /// The map-only terms of coverage; pass the result to coverageViews while the map is unchanged.
  CoverageCache<T> prepareCoverage(const GaussianParams<T>& g) const;

  /// The slow, obvious reference: per pixel, every Gaussian whose tile rectangle holds the pixel,
  /// in depth order, same constants. For tests.
  RenderOutput<T> forwardReference(const GaussianParams<T>& g, const PinholeCamera& camera, const Pose& T_W_C) const;

  const RasterConfig& config() const { return config_; }

 private:
  void project(const GaussianParams<T>& g, const PinholeCamera& camera, const Pose& T_W_C, int tiles_x, int tiles_y,
               Projection<T>& p) const;
  RasterConfig config_;
};

extern template class Rasterizer<float>;
extern template class Rasterizer<double>;

}  // namespace occamview
