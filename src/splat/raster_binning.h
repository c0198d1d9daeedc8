#pragma once
// The rasteriser's binning stage: Gaussians sorted front to back (a radix sort of the depths) and
// counted into the tiles their footprint rectangle covers (a stable counting sort).

#include <algorithm>
#include <bit>
#include <cstdint>
#include <type_traits>
#include <vector>

#include "occamview/splat/rasterizer.h"

namespace occamview::raster {

// Every tile of a rectangle of at most 2 × 2 tiles: what binByRect's callers without a tile test pass.
struct AllCells {
  std::uint32_t operator()(std::size_t) const { return 15u; }
};

// Counting sort of items into the tiles their rectangle ([x0, x1) x [y0, y1) in tile units, as
// `rectOf(k)` returns it) covers: offsets [tiles + 1], and ids (idOf(k)) in item order within each
// tile (the sort is stable). The counts need the rectangles only, in any order: countRect(c) for
// c < n_count gives the same rectangles (an empty one is skipped), for a caller whose items are a
// scattered order of an array it can read in sequence. `cells` may leave tiles of a rectangle of
// at most 2 × 2 tiles out: cells(c) is its mask (bit dy·2 + dx for the tile (x0 + dx, y0 + dy)),
// asked with the count index c and with the id of the item (the same mask for both: the caller's
// duty); larger rectangles keep every tile.
template <typename CountRect, typename RectOf, typename IdOf, typename Cells = AllCells>
void binByRect(std::size_t n_count, CountRect countRect, std::size_t n, RectOf rectOf, IdOf idOf, int tiles, int tiles_x,
               std::vector<std::uint32_t>& offsets, std::vector<std::uint32_t>& ids, Cells cells = {}) {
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
      const std::uint32_t wide = w == 2, tall = h == 2, m = cells(c);
      cnt[base] += m & 1u;  // w, h >= 1 for a binned rectangle
      cnt[base + 1] += wide & (m >> 1);
      cnt[base + tiles_x] += tall & (m >> 2);
      cnt[base + tiles_x + 1] += wide & tall & (m >> 3);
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
      const std::uint32_t m = cells(static_cast<std::size_t>(id));
      const std::uint32_t first = m & 1u, wide = (w == 2) & (m >> 1), tall = (h == 2) & (m >> 2),
                          both = (w == 2) & (h == 2) & (m >> 3);
      out[first ? at[base] : total] = id;
      at[base] += first;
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
// `id` receives the order; the working arrays are kept by the calling thread between calls.
template <typename T>
void visibleFrontToBack(const Projection<T>& p, std::size_t n, std::vector<std::uint32_t>& id) {
  using Key = std::conditional_t<std::is_same_v<T, float>, std::uint32_t, std::uint64_t>;
  static_assert(sizeof(Key) == sizeof(T));
  thread_local std::vector<Key> key, key2;
  thread_local std::vector<std::uint32_t> id2;
  key.resize(n);
  id.resize(n);
  std::size_t m = 0;
  for (std::size_t i = 0; i < n; ++i) {  // branch-free compaction of the visible ones
    key[m] = std::bit_cast<Key>(p.p_C[3 * i + 2]);
    id[m] = static_cast<std::uint32_t>(i);
    m += p.tile_rect[4 * i] < p.tile_rect[4 * i + 2];  // else culled or off the image
  }
  key.resize(m);
  id.resize(m);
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
}

// Sorts Gaussians into tiles, front to back (each list in depthOrder): into the tiles of its
// rectangle its α_min region reaches (Projection::tile_mask, the exact tile test).
template <typename T>
void binTiles(const Projection<T>& p, std::size_t n, int tiles, int tiles_x, std::vector<std::uint32_t>& offsets,
              std::vector<std::uint32_t>& ids) {
  thread_local std::vector<std::uint32_t> order;
  visibleFrontToBack(p, n, order);
  // Counted in index order (the rectangles in sequence), filled in depth order.
  binByRect(
      n, [&](std::size_t i) { return &p.tile_rect[4 * i]; }, order.size(),
      [&](std::size_t k) { return &p.tile_rect[4 * order[k]]; }, [&](std::size_t k) { return order[k]; }, tiles, tiles_x, offsets,
      ids, [&p](std::size_t i) { return static_cast<std::uint32_t>(p.tile_mask[i]); });
}

}  // namespace occamview::raster
