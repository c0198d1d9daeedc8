// The rasteriser's forward stage (see rasterizer.h), following the reference 3DGS rasteriser
// (diff-gaussian-rasterization): project, bin into tiles, sort by depth, composite front to back.
#include "occamview/core/error.h"
#include "occamview/splat/rasterizer.h"
#include "raster_binning.h"
#include "raster_tile.h"

namespace occamview {

using namespace raster;

namespace {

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

// Forward compositing of one tile (up to 16 × 16 pixels from (px0, py), nx × ny inside the image),
// written straight into the images. Each list entry updates the tile rows it reaches (reachRows),
// a row at a time; the compositing chain of one pixel (T depends on the previous T) overlaps with
// the entry's other rows. A pixel that has stopped keeps its transmittance with the sign flipped
// (Tr < 0), which saves a separate "done" mask; lanes outside the image start stopped.
template <typename T, int W>
[[gnu::always_inline]] inline TilePairs compositeTile(const TileList<T>& L, std::size_t count, int px0, int py, int nx, int ny,
                                                      const RasterConfig& cfg, const ImageOut<T>& img) {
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
    if (j + kPrefetchAhead < count) L.prefetch(j + kPrefetchAhead, false);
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

// The float kernels exist twice: the baseline (AVX2 + FMA, what the project is built for) and an
// AVX-512 build of the same template, chosen at run time (simdLevel()).
TilePairs compositeTileF8(const TileList<float>& L, std::size_t count, int px0, int py, int nx, int ny, const RasterConfig& cfg,
                          const ImageOut<float>& img) {
  return compositeTile<float, 8>(L, count, px0, py, nx, ny, cfg, img);
}
OCCAMVIEW_TARGET_AVX512 TilePairs compositeTileF16(const TileList<float>& L, std::size_t count, int px0, int py, int nx, int ny,
                                                   const RasterConfig& cfg, const ImageOut<float>& img) {
  return compositeTile<float, 16>(L, count, px0, py, nx, ny, cfg, img);
}
template <typename T>
TilePairs compositeRowAny(const TileList<T>& L, std::size_t count, int px0, int py, int nx, int ny, const RasterConfig& cfg,
                          const ImageOut<T>& img) {
  if constexpr (std::is_same_v<T, float>) {
    return simdLevel() == SimdLevel::kAvx512 ? compositeTileF16(L, count, px0, py, nx, ny, cfg, img)
                                             : compositeTileF8(L, count, px0, py, nx, ny, cfg, img);
  } else
    return compositeTile<T, 1>(L, count, px0, py, nx, ny, cfg, img);
}
}  // namespace

template <typename T>
RenderOutput<T> Rasterizer<T>::forward(const GaussianParams<T>& g, const PinholeCamera& camera, const Pose& T_W_C) const {
  RenderOutput<T> out;
  forward(g, camera, T_W_C, out);
  return out;
}

template <typename T>
void Rasterizer<T>::forward(const GaussianParams<T>& g, const PinholeCamera& camera, const Pose& T_W_C,
                            RenderOutput<T>& out) const {
  camera.validate("rasterizer camera");
  const CamT K = camOf(camera);
  sizeRender(out, K.W, K.H);  // every tile writes all its pixels below
  project(g, camera, T_W_C, K.tiles_x, K.tiles_y, out.proj);
  const int tiles = K.tiles_x * K.tiles_y;
  const int threads = threadsFor(config_);
  binTiles(out.proj, g.n, tiles, K.tiles_x, out.tile_offsets, out.tile_ids);
  std::uint64_t pairs = 0, listed = 0;
  const ImageOut<T> img{out.color.data(), out.depth.data(), out.silhouette.data(), out.final_T.data(), out.n_contrib.data(), K.W};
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
}

template class Rasterizer<float>;
template class Rasterizer<double>;

}  // namespace occamview
