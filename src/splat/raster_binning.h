#pragma once
// The rasteriser's binning stage: Gaussians sorted front to back (a radix sort of the depths) and
// counted into the tiles their footprint rectangle covers (a stable counting sort).

#include <omp.h>

#include <algorithm>
#include <bit>
#include <cstdint>
#include <type_traits>
#include <vector>

#include "occamview/splat/rasterizer.h"

namespace occamview::raster {

// For each item of a binning, where its entries are in the tile lists (binByRect's `where`).
struct EntryPositions {
  std::vector<std::uint32_t>& offsets;  ///< [items + 1]
  std::vector<std::uint32_t>& pos;      ///< positions in the ids, item by item, each in tile order
};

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
// With `where`, also the inverse: for each count index c (the ids must be count indices), the
// positions in `ids` of its entries, in tile order, are where->pos[where->offsets[c] …
// where->offsets[c + 1]).
template <typename CountRect, typename RectOf, typename IdOf, typename Cells = AllCells>
void binByRect(std::size_t n_count, CountRect countRect, std::size_t n, RectOf rectOf, IdOf idOf, int tiles, int tiles_x,
               std::vector<std::uint32_t>& offsets, std::vector<std::uint32_t>& ids, Cells cells = {},
               EntryPositions* where = nullptr) {
  std::uint32_t* per_item = nullptr;  // entries of each count index, then their first position
  if (where) {
    where->offsets.resize(n_count + 1);
    per_item = where->offsets.data();
  }
  // Rectangles of at most 2 × 2 tiles (nearly all: a footprint narrower than a tile) take a
  // branch-free path that visits four cells and adds 0 or 1 to each (a cell outside the
  // rectangle gets 0; the counters are padded so that every such index exists; a fill for a
  // cell outside goes to a spare slot at the end); larger ones loop.
  std::vector<std::uint32_t> count(static_cast<std::size_t>(tiles) + tiles_x + 2, 0);
  std::uint32_t* const cnt = count.data();
  for (std::size_t c = 0; c < n_count; ++c) {
    const std::int32_t* r = countRect(c);
    const int w = r[2] - r[0], h = r[3] - r[1];
    if (w <= 0 || h <= 0) {
      if (per_item) per_item[c] = 0;
      continue;
    }
    if (w <= 2 && h <= 2) {
      const int base = r[1] * tiles_x + r[0];
      const std::uint32_t wide = w == 2, tall = h == 2, m = cells(c);
      const std::uint32_t c0 = m & 1u, c1 = wide & (m >> 1), c2 = tall & (m >> 2), c3 = wide & tall & (m >> 3);
      cnt[base] += c0;  // w, h >= 1 for a binned rectangle
      cnt[base + 1] += c1;
      cnt[base + tiles_x] += c2;
      cnt[base + tiles_x + 1] += c3;
      if (per_item) per_item[c] = c0 + c1 + c2 + c3;
      continue;
    }
    for (int ty = r[1]; ty < r[3]; ++ty) {
      for (int tx = r[0]; tx < r[2]; ++tx) ++cnt[ty * tiles_x + tx];
    }
    if (per_item) per_item[c] = static_cast<std::uint32_t>(w * h);
  }
  offsets.assign(static_cast<std::size_t>(tiles) + 1, 0);
  for (int t = 0; t < tiles; ++t) offsets[t + 1] = offsets[t] + cnt[t];
  const std::uint32_t total = offsets[tiles];
  ids.resize(static_cast<std::size_t>(total) + 1);  // + the spare slot, dropped below
  std::vector<std::uint32_t> fill(count.size(), total);
  std::copy(offsets.begin(), offsets.end() - 1, fill.begin());
  std::uint32_t* const at = fill.data();
  std::uint32_t* const out = ids.data();
  std::uint32_t* pos = nullptr;  // where->pos, + a spare slot
  if (where) {
    std::uint32_t run = 0;  // exclusive prefix sum of the counts
    for (std::size_t c = 0; c < n_count; ++c) {
      const std::uint32_t k = per_item[c];
      per_item[c] = run;
      run += k;
    }
    per_item[n_count] = run;
    where->pos.resize(static_cast<std::size_t>(run) + 1);
    pos = where->pos.data();
  }
  for (std::size_t k = 0; k < n; ++k) {
    const std::int32_t* r = rectOf(k);
    const std::uint32_t id = idOf(k);
    const int w = r[2] - r[0], h = r[3] - r[1];
    if (w <= 2 && h <= 2) {
      const int base = r[1] * tiles_x + r[0];
      const std::uint32_t m = cells(static_cast<std::size_t>(id));
      const std::uint32_t first = m & 1u, wide = (w == 2) & (m >> 1), tall = (h == 2) & (m >> 2),
                          both = (w == 2) & (h == 2) & (m >> 3);
      if (pos) {  // the four cells in tile order; an absent one writes the spare slot
        const std::uint32_t spare = per_item[n_count];
        std::uint32_t q = per_item[id];
        pos[first ? q : spare] = at[base];
        q += first;
        pos[wide ? q : spare] = at[base + 1];
        q += wide;
        pos[tall ? q : spare] = at[base + tiles_x];
        q += tall;
        pos[both ? q : spare] = at[base + tiles_x + 1];
      }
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
    std::uint32_t q = pos ? per_item[id] : 0;
    for (int ty = r[1]; ty < r[3]; ++ty) {
      for (int tx = r[0]; tx < r[2]; ++tx) {
        if (pos) pos[q++] = at[ty * tiles_x + tx];
        out[at[ty * tiles_x + tx]++] = id;
      }
    }
  }
  ids.resize(total);
  if (where) where->pos.resize(per_item[n_count]);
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
// `id` receives the order; the working arrays are kept by the calling thread between calls. The
// sort runs on up to `threads` threads, each counting and then scattering a contiguous part of the
// keys (a part's items land after those of the parts before it: the same stable order as one
// thread's), 11 bits a pass (3 passes for float depths).
template <typename T>
void visibleFrontToBack(const Projection<T>& p, std::size_t n, std::vector<std::uint32_t>& id, int threads = 1) {
  using Key = std::conditional_t<std::is_same_v<T, float>, std::uint32_t, std::uint64_t>;
  static_assert(sizeof(Key) == sizeof(T));
  constexpr unsigned kBits = 11, kBuckets = 1u << kBits;
  thread_local std::vector<Key> key, key2;
  thread_local std::vector<std::uint32_t> id2;
  thread_local std::vector<std::size_t> hist;  // [parts][kBuckets] counts, then as many next slots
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
  const int parts = static_cast<int>(std::clamp<std::size_t>(m / 32768, 1, static_cast<std::size_t>(std::max(threads, 1))));
  hist.resize(2 * static_cast<std::size_t>(parts) * kBuckets);
  Key *const key_p = key.data(), *const key2_p = key2.data();
  std::uint32_t *const id_p = id.data(), *const id2_p = id2.data();
  std::size_t* const counts = hist.data();  // (a thread_local: the workers take the pointer)
  bool swapped = false;
#pragma omp parallel num_threads(parts)
  {
    const std::size_t team = static_cast<std::size_t>(omp_get_num_threads()), t = static_cast<std::size_t>(omp_get_thread_num());
    const std::size_t lo = m * t / team, hi = m * (t + 1) / team;
    Key *k1 = key_p, *k2 = key2_p;  // this thread's view of which array holds the current order
    std::uint32_t *i1 = id_p, *i2 = id2_p;
    std::size_t* h = counts + t * kBuckets;             // this part's counts
    std::size_t* at = counts + (parts + t) * kBuckets;  // and its next slot per digit
    for (unsigned shift = 0; shift < 8 * sizeof(Key); shift += kBits) {
      std::fill(h, h + kBuckets, std::size_t{0});
      for (std::size_t k = lo; k < hi; ++k) ++h[(k1[k] >> shift) & (kBuckets - 1)];
#pragma omp barrier
      bool one_digit = false;  // every key has the same digit: the order is kept, no pass
      for (unsigned d = 0; d < kBuckets && !one_digit; ++d) {
        std::size_t c = 0;
        for (std::size_t q = 0; q < team; ++q) c += counts[q * kBuckets + d];
        one_digit = c == m;
      }
      if (!one_digit) {
        // This part's start for digit d: every key with a smaller digit, then the same digit in
        // the parts before it.
        std::size_t before = 0;
        for (unsigned d = 0; d < kBuckets; ++d) {
          std::size_t mine = before;
          for (std::size_t q = 0; q < team; ++q) {
            if (q < t) mine += counts[q * kBuckets + d];
            before += counts[q * kBuckets + d];
          }
          at[d] = mine;
        }
      }
#pragma omp barrier
      if (!one_digit) {
        for (std::size_t k = lo; k < hi; ++k) {
          const std::size_t to = at[(k1[k] >> shift) & (kBuckets - 1)]++;
          k2[to] = k1[k];
          i2[to] = i1[k];
        }
        std::swap(k1, k2);
        std::swap(i1, i2);
        if (t == 0) swapped = !swapped;
      }
#pragma omp barrier
    }
  }
  if (swapped) {
    key.swap(key2);
    id.swap(id2);
  }
}

// Sorts Gaussians into tiles, front to back (each list in depthOrder): into the tiles of its
// rectangle its α_min region reaches (Projection::tile_mask, the exact tile test).
template <typename T>
void binTiles(const Projection<T>& p, std::size_t n, int tiles, int tiles_x, std::vector<std::uint32_t>& offsets,
              std::vector<std::uint32_t>& ids, EntryPositions* where = nullptr, int threads = 1) {
  thread_local std::vector<std::uint32_t> order;
  visibleFrontToBack(p, n, order, threads);
  // Counted in index order (the rectangles in sequence), filled in depth order.
  binByRect(
      n, [&](std::size_t i) { return &p.tile_rect[4 * i]; }, order.size(),
      [&](std::size_t k) { return &p.tile_rect[4 * order[k]]; }, [&](std::size_t k) { return order[k]; }, tiles, tiles_x, offsets,
      ids, [&p](std::size_t i) { return static_cast<std::uint32_t>(p.tile_mask[i]); }, where);
}

}  // namespace occamview::raster
