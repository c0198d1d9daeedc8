#pragma once
// Inside the rasteriser: what the forward and the backward tile kernels share — a tile's list read
// in place, the rows an entry reaches, the per-entry column terms — and an empty render.

#include <cstdint>
#include <vector>

#include "raster_math.h"

namespace occamview::raster {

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

// A render of the camera's size whose images are about to be overwritten: sized, not cleared.
template <typename T>
void sizeRender(RenderOutput<T>& out, int width, int height) {
  out.width = width;
  out.height = height;
  const std::size_t np = static_cast<std::size_t>(width) * height;
  out.color.resize(3 * np);
  out.depth.resize(np);
  out.silhouette.resize(np);
  out.final_T.resize(np);
  out.n_contrib.resize(np);
}

// One tile's list, read in place from the projection and the parameters: the kernels take each
// entry's terms once, as scalars, so a copy into per-tile arrays (what this was) only added a pass.
// The entries' lines are scattered (ids in depth order), so the kernels prefetch a few ahead.
template <typename T>
struct TileList {
  struct Entry {
    T mx, my, ca, cb, cc, log2_o, r, g, b, z, reach, reach_x;
  };
  const std::uint32_t* ids;
  const T *mean2d, *conic, *log2_opacity, *rgb, *p_C, *row_reach, *col_reach;
  TileList(const Projection<T>& p, const GaussianParams<T>& g, const std::uint32_t* list)
      : ids(list),
        mean2d(p.mean2d.data()),
        conic(p.conic.data()),
        log2_opacity(p.log2_opacity.data()),
        rgb(g.rgb),
        p_C(p.p_C.data()),
        row_reach(p.row_reach.data()),
        col_reach(p.col_reach.data()) {}
  [[gnu::always_inline]] Entry operator[](std::size_t j) const {
    const std::size_t i = ids[j];
    return {mean2d[2 * i], mean2d[2 * i + 1], conic[3 * i],   conic[3 * i + 1], conic[3 * i + 2], log2_opacity[i],
            rgb[3 * i],    rgb[3 * i + 1],    rgb[3 * i + 2], p_C[3 * i + 2],   row_reach[i],     col_reach[i]};
  }
  [[gnu::always_inline]] void prefetch(std::size_t j) const {
    const std::size_t i = ids[j];
    __builtin_prefetch(mean2d + 2 * i);
    __builtin_prefetch(conic + 3 * i);
    __builtin_prefetch(log2_opacity + i);
    __builtin_prefetch(rgb + 3 * i);
    __builtin_prefetch(p_C + 3 * i + 2);
    __builtin_prefetch(row_reach + i);
    __builtin_prefetch(col_reach + i);
  }
};
// How many entries ahead the kernels prefetch.
constexpr std::size_t kPrefetchAhead = 4;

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

// The vectors [h0, h1] of W lanes of a tile row (from column x0; nx columns in the image) that
// hold a column within |x − mx| ≤ reach; false when there is none. Outside them α < alpha_min on
// every row, so skipping them is exact, as for the rows.
template <int W, typename T>
[[gnu::always_inline]] inline bool reachVecs(T mx, T reach, int x0, int nx, int& h0, int& h1) {
  if (!(reach >= T(0))) return false;
  const T lo = std::ceil(mx - reach) - static_cast<T>(x0), hi = std::floor(mx + reach) - static_cast<T>(x0);
  const int c0 = lo > T(0) ? static_cast<int>(lo) : 0;
  const int c1 = hi < static_cast<T>(nx - 1) ? static_cast<int>(hi) : nx - 1;
  h0 = c0 / W;
  h1 = c1 / W;
  return c0 <= c1;
}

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

}  // namespace occamview::raster
