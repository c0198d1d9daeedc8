// The rasteriser's reference: every pixel composited in double precision over the depth-sorted
// list of the Gaussians whose tile rectangle holds it. Slow; the tests' ground truth for forward().
#include <numeric>

#include "occamview/splat/rasterizer.h"
#include "raster_binning.h"
#include "raster_tile.h"

namespace occamview {

using namespace raster;

template <typename T>
RenderOutput<T> Rasterizer<T>::forwardReference(const GaussianParams<T>& g, const PinholeCamera& camera,
                                                const Pose& T_W_C) const {
  const CamT K = camOf(camera);
  RenderOutput<T> out;
  initRender(out, K.W, K.H);
  project(g, camera, T_W_C, K.tiles_x, K.tiles_y, out.proj);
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
        const double power =
            -0.5 * (out.proj.conic[3 * i] * dx * dx + out.proj.conic[3 * i + 2] * dy * dy) - out.proj.conic[3 * i + 1] * dx * dy;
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
