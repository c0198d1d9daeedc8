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
  /// `columns`: also col_reach (the backward pass reads it, the forward pass does not).
  [[gnu::always_inline]] void prefetch(std::size_t j, bool columns) const {
    const std::size_t i = ids[j];
    __builtin_prefetch(mean2d + 2 * i);
    __builtin_prefetch(conic + 3 * i);
    __builtin_prefetch(log2_opacity + i);
    __builtin_prefetch(rgb + 3 * i);
    __builtin_prefetch(p_C + 3 * i + 2);
    __builtin_prefetch(row_reach + i);
    if (columns) __builtin_prefetch(col_reach + i);
  }
};
// How many entries ahead the kernels prefetch.
constexpr std::size_t kPrefetchAhead = 4;

// The pixel indices [i0, i1] among `count` from `origin` (a tile's rows from y0, or its columns
// from x0) within |p − m| ≤ reach of a mean m; false when there is none.
template <typename T>
[[gnu::always_inline]] inline bool reachSpan(T m, T reach, int origin, int count, int& i0, int& i1) {
  if (!(reach >= T(0))) return false;
  const T lo = std::ceil(m - reach) - static_cast<T>(origin), hi = std::floor(m + reach) - static_cast<T>(origin);
  i0 = lo > T(0) ? static_cast<int>(lo) : 0;
  i1 = hi < static_cast<T>(count - 1) ? static_cast<int>(hi) : count - 1;
  return i0 <= i1;
}

// The lanes [k0, k1) of a tile (k = row · kTileSize + column) on the rows y0 + row, row < ny,
// within |y − my| ≤ reach; false when there are none.
template <typename T>
[[gnu::always_inline]] inline bool reachRows(T my, T reach, int y0, int ny, int& k0, int& k1) {
  int r0, r1;
  if (!reachSpan(my, reach, y0, ny, r0, r1)) return false;
  k0 = r0 * kTileSize;
  k1 = (r1 + 1) * kTileSize;
  return true;
}

// The vectors [h0, h1] of W lanes of a tile row (from column x0; nx columns in the image) that
// hold a column within |x − mx| ≤ reach; false when there is none. Outside them α < alpha_min on
// every row, so skipping them is exact, as for the rows.
template <int W, typename T>
[[gnu::always_inline]] inline bool reachVecs(T mx, T reach, int x0, int nx, int& h0, int& h1) {
  int c0, c1;
  if (!reachSpan(mx, reach, x0, nx, c0, c1)) return false;
  h0 = c0 / W;
  h1 = c1 / W;
  return true;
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
