#include "occamview/occupancy/ray_query.h"

#include <immintrin.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "occamview/core/simd.h"

namespace occamview {

// The walk of traverseSegment (internal/traverse_impl.h): the same start (startSegmentWalk) and
// the same steps — t_max accumulated by t_delta, the tie tolerance — so it visits the same voxels;
// only the bookkeeping differs. The axis update is branch-free (which axes step is
// data-dependent and unpredictable; adding 0.0 or 0 to an axis that does not step leaves it
// bit-for-bit unchanged) and the voxel is tracked as a linear index into the label array.
std::optional<VoxelIndex> firstOccupied(const OccupancyGrid& grid, const Vec3d& a, const VoxelIndex& target) {
  SegmentWalkStart w;
  if (!startSegmentWalk(grid, a, grid.center(target), w)) return std::nullopt;
  const Vec3i dims = grid.dims();
  int* idx = w.idx;
  const int* step = w.step;
  double* t_max = w.t_max;
  const double* t_delta = w.t_delta;
  const double t1 = w.t1;
  const std::ptrdiff_t stride[3] = {1, dims.x(), static_cast<std::ptrdiff_t>(dims.x()) * dims.y()};
  const std::ptrdiff_t lin_step[3] = {step[0] * stride[0], step[1] * stride[1], step[2] * stride[2]};
  const VoxelIndex own_v = grid.voxelAt(a);
  const std::ptrdiff_t own = grid.inBounds(own_v) ? static_cast<std::ptrdiff_t>(grid.linear(own_v)) : -1;
  const auto tgt = static_cast<std::ptrdiff_t>(grid.linear(target));
  std::ptrdiff_t lin = idx[0] * stride[0] + idx[1] * stride[1] + idx[2] * stride[2];
  const std::uint8_t* labels = grid.raw().data();
  const auto occ = static_cast<std::uint8_t>(VoxelState::kOccupied);
  while (true) {
    if (lin == tgt) return std::nullopt;  // reached: the target itself never blocks
    if (labels[lin] == occ && lin != own) return grid.fromLinear(static_cast<std::size_t>(lin));
    const double tm = std::min({t_max[0], t_max[1], t_max[2]});
    if (tm > t1) return std::nullopt;
    // traverseSegment's tolerance 1e-12·max(1, |tm|) is exactly 1e-12 here: 0 ≤ tm ≤ t1 ≤ 1.
    const double thr = tm + 1e-12;
    bool out = false;
    for (int k = 0; k < 3; ++k) {
      const bool m = t_max[k] <= thr;
      idx[k] += m ? step[k] : 0;
      lin += m ? lin_step[k] : 0;
      t_max[k] += m ? t_delta[k] : 0.0;
      out |= static_cast<unsigned>(idx[k]) >= static_cast<unsigned>(dims[k]);
    }
    if (out) return std::nullopt;
  }
}

bool hiddenBehindOccupiedLayer(const OccupancyGrid& grid, const Vec3d& o, const Vec3d& bmin, const Vec3d& bmax) {
  const double s = grid.voxelSize();
  const Vec3d lo = grid.origin_W();
  const Vec3i n = grid.dims();
  auto cell = [&](double x, int k) { return static_cast<int>(std::floor((x - lo[k]) / s)); };
  // An origin on (or outside) the grid's outer layer could leave the grid on the way, where
  // nothing blocks.
  for (int k = 0; k < 3; ++k) {
    const int c = cell(o[k], k);
    if (c < 1 || c > n[k] - 2) return false;
  }
  const std::uint8_t* labels = grid.raw().data();
  const auto occ = static_cast<std::uint8_t>(VoxelState::kOccupied);
  const std::ptrdiff_t stride[3] = {1, n.x(), static_cast<std::ptrdiff_t>(n.x()) * n.y()};
  const Vec3d mid = 0.5 * (bmin + bmax);
  for (int k = 0; k < 3; ++k) {
    const int oc = cell(o[k], k), t_lo = cell(bmin[k], k), t_hi = cell(bmax[k], k);
    int first, last;  // the layers strictly between the origin's voxel and every target's
    if (t_lo > oc + 1) {
      first = oc + 1;
      last = t_lo - 1;
    } else if (t_hi < oc - 1) {
      first = t_hi + 1;
      last = oc - 1;
    } else {
      continue;
    }
    const int a = (k + 1) % 3, b = (k + 2) % 3;  // the layer's own axes
    for (int i = first; i <= last; ++i) {
      const double x0 = lo[k] + i * s, x1 = x0 + s;
      // First the voxel where the segment to the box's middle crosses the layer's near plane: in
      // free space (most layers) that already rules the layer out.
      {
        const double t = ((mid[k] > o[k] ? x0 : x1) - o[k]) / (mid[k] - o[k]);
        const int ca = cell(o[a] + t * (mid[a] - o[a]), a), cb = cell(o[b] + t * (mid[b] - o[b]), b);
        if (ca < 0 || ca >= n[a] || cb < 0 || cb >= n[b]) continue;
        if (labels[i * stride[k] + ca * stride[a] + cb * stride[b]] != occ) continue;
      }
      // The crossings of every segment o → p (p in the box) with the slab x0 ≤ x_k ≤ x1: each
      // coordinate o_a + (x − o_k)·(p_a − o_a)/(p_k − o_k) is monotone in p_a, in p_k and in x, so
      // its extremes are at the box corners and the two planes.
      double a_min = std::numeric_limits<double>::infinity(), a_max = -a_min, b_min = a_min, b_max = -a_min;
      for (int c = 0; c < 8; ++c) {
        const Vec3d p(c & 1 ? bmax.x() : bmin.x(), c & 2 ? bmax.y() : bmin.y(), c & 4 ? bmax.z() : bmin.z());
        for (const double x : {x0, x1}) {
          const double t = (x - o[k]) / (p[k] - o[k]);
          const double va = o[a] + t * (p[a] - o[a]), vb = o[b] + t * (p[b] - o[b]);
          a_min = std::min(a_min, va);
          a_max = std::max(a_max, va);
          b_min = std::min(b_min, vb);
          b_max = std::max(b_max, vb);
        }
      }
      // A walk's voxel holds a point of its segment to within its rounding (~1e-11 m: t to
      // 1e-12, the tie tolerance, over at most the grid's diagonal), far inside the margin eps.
      // The crossings lie inside the grid (the origin and the centres are), so the margin is
      // clipped to it.
      const double eps = 1e-4 * s;
      if (cell(a_min, a) < 0 || cell(a_max, a) >= n[a] || cell(b_min, b) < 0 || cell(b_max, b) >= n[b]) continue;
      const int a0 = std::max(0, cell(a_min - eps, a)), a1 = std::min(n[a] - 1, cell(a_max + eps, a));
      const int b0 = std::max(0, cell(b_min - eps, b)), b1 = std::min(n[b] - 1, cell(b_max + eps, b));
      bool full = true;
      for (int vb = b0; vb <= b1 && full; ++vb) {
        const std::uint8_t* row = labels + i * stride[k] + vb * stride[b];
        for (int va = a0; va <= a1; ++va) {
          if (row[va * stride[a]] != occ) {
            full = false;
            break;
          }
        }
      }
      if (full) return true;
    }
  }
  return false;
}

namespace {

// Four walks of firstOccupied in the four double lanes of AVX2 registers. Each lane does the
// scalar step with the same operations in the same order (min, + 1e-12, <=, add of t_delta or
// of 0), so its values are those of the scalar walk bit for bit. Per axis a lane also counts the
// steps it may still take before leaving the grid (the scalar walk's bounds test on idx).
// What every walk of one visibleFrom call shares: the grid, the origin, the targets and answers,
// the linear strides and the origin's own voxel (−1 outside the grid: it never blocks).
struct WalkContext {
  WalkContext(const OccupancyGrid& g, const Vec3d& origin, std::span<const VoxelIndex> t, std::uint8_t* out)
      : grid(g), a(origin), targets(t), visible(out) {
    const Vec3i dims = g.dims();
    stride[0] = 1;
    stride[1] = dims.x();
    stride[2] = static_cast<std::int64_t>(dims.x()) * dims.y();
    const VoxelIndex own_v = g.voxelAt(origin);
    own = g.inBounds(own_v) ? static_cast<std::int64_t>(g.linear(own_v)) : -1;
  }
  const OccupancyGrid& grid;
  const Vec3d& a;
  std::span<const VoxelIndex> targets;
  std::uint8_t* visible;
  std::int64_t stride[3];
  std::int64_t own;
};

class WalkPacket {
 public:
  struct Shared : WalkContext {
    std::size_t next = 0;  // the next target to take
  };
  using Own = __m256i;
  static Own broadcastOwn(std::int64_t own) { return _mm256_set1_epi64x(own); }

  /// Fills every lane; the number of lanes that hold a walk.
  int start(Shared& sh) {
    int live = 0;
    for (int l = 0; l < 4; ++l) live += load(sh, l);
    toRegs();
    return live;
  }

  /// Checks the current voxel of every lane and steps; the lanes whose walk ended (bits).
  int step(const std::uint8_t* labels, std::uint8_t occ, Own own4) {
    alignas(32) std::int64_t at[4];
    _mm256_store_si256(reinterpret_cast<__m256i*>(at), lin_);
    const int occ_bits =
        (labels[at[0]] == occ) | (labels[at[1]] == occ) << 1 | (labels[at[2]] == occ) << 2 | (labels[at[3]] == occ) << 3;
    tgt_bits_ = _mm256_movemask_pd(_mm256_castsi256_pd(_mm256_cmpeq_epi64(lin_, tgt_)));
    const int own_bits = _mm256_movemask_pd(_mm256_castsi256_pd(_mm256_cmpeq_epi64(lin_, own4)));
    blocked_ = occ_bits & ~own_bits & ~tgt_bits_;
    // The step (its result is dropped for a lane that ends here).
    const __m256d tm = _mm256_min_pd(_mm256_min_pd(tx_, ty_), tz_);
    const int beyond = _mm256_movemask_pd(_mm256_cmp_pd(tm, t1_, _CMP_GT_OQ));
    // traverseSegment's tolerance 1e-12·max(1, |tm|) is exactly 1e-12 here: 0 ≤ tm ≤ t1 ≤ 1.
    const __m256d thr = _mm256_add_pd(tm, _mm256_set1_pd(1e-12));
    const __m256d mx = _mm256_cmp_pd(tx_, thr, _CMP_LE_OQ);
    const __m256d my = _mm256_cmp_pd(ty_, thr, _CMP_LE_OQ);
    const __m256d mz = _mm256_cmp_pd(tz_, thr, _CMP_LE_OQ);
    tx_ = _mm256_add_pd(tx_, _mm256_and_pd(mx, _mm256_load_pd(td_[0])));
    ty_ = _mm256_add_pd(ty_, _mm256_and_pd(my, _mm256_load_pd(td_[1])));
    tz_ = _mm256_add_pd(tz_, _mm256_and_pd(mz, _mm256_load_pd(td_[2])));
    const __m256i ix = _mm256_castpd_si256(mx), iy = _mm256_castpd_si256(my), iz = _mm256_castpd_si256(mz);
    lin_ = _mm256_add_epi64(lin_, _mm256_and_si256(ix, loadI(ls_[0])));
    lin_ = _mm256_add_epi64(lin_, _mm256_and_si256(iy, loadI(ls_[1])));
    lin_ = _mm256_add_epi64(lin_, _mm256_and_si256(iz, loadI(ls_[2])));
    cx_ = _mm256_add_epi64(cx_, ix);  // a mask is −1 where the axis steps
    cy_ = _mm256_add_epi64(cy_, iy);
    cz_ = _mm256_add_epi64(cz_, iz);
    const int out = _mm256_movemask_pd(_mm256_castsi256_pd(_mm256_or_si256(_mm256_or_si256(cx_, cy_), cz_)));
    return (tgt_bits_ | blocked_ | beyond | out) & act_bits_;
  }

  /// Writes the answers of the `ended` lanes and refills them; the change in live lanes (≤ 0).
  int finish(Shared& sh, int ended) {
    _mm256_store_pd(tm_[0], tx_);
    _mm256_store_pd(tm_[1], ty_);
    _mm256_store_pd(tm_[2], tz_);
    _mm256_store_si256(reinterpret_cast<__m256i*>(lin_a_), lin_);
    _mm256_store_si256(reinterpret_cast<__m256i*>(left_[0]), cx_);
    _mm256_store_si256(reinterpret_cast<__m256i*>(left_[1]), cy_);
    _mm256_store_si256(reinterpret_cast<__m256i*>(left_[2]), cz_);
    int lost = 0;
    for (int l = 0; l < 4; ++l) {
      if (!(ended >> l & 1)) continue;
      // In firstOccupied's order: the target, then an occupied voxel, then the end or the grid's edge.
      sh.visible[slot_[l]] = (tgt_bits_ >> l & 1) ? 1 : (blocked_ >> l & 1) ? 0 : 1;
      if (!load(sh, l)) --lost;
    }
    toRegs();
    return lost;
  }

 private:
  static __m256i loadI(const std::int64_t* p) { return _mm256_load_si256(reinterpret_cast<const __m256i*>(p)); }

  // Lane l takes the next target that needs a walk, or becomes inert (no motion, reading voxel 0,
  // never reported) when none is left.
  bool load(Shared& sh, int l) {
    const Vec3i dims = sh.grid.dims();
    constexpr std::int64_t kMany = std::numeric_limits<std::int64_t>::max() / 2;
    while (sh.next < sh.targets.size()) {
      const std::size_t i = sh.next++;
      SegmentWalkStart w;
      if (!startSegmentWalk(sh.grid, sh.a, sh.grid.center(sh.targets[i]), w)) {
        sh.visible[i] = 1;  // the segment misses the grid: outside reads unknown, nothing blocks
        continue;
      }
      for (int k = 0; k < 3; ++k) {
        tm_[k][l] = w.t_max[k];
        td_[k][l] = w.t_delta[k];
        ls_[k][l] = w.step[k] * sh.stride[k];
        left_[k][l] = w.step[k] > 0 ? dims[k] - 1 - w.idx[k] : w.step[k] < 0 ? w.idx[k] : kMany;
      }
      t1_a_[l] = w.t1;
      lin_a_[l] = w.idx[0] * sh.stride[0] + w.idx[1] * sh.stride[1] + w.idx[2] * sh.stride[2];
      tgt_a_[l] = static_cast<std::int64_t>(sh.grid.linear(sh.targets[i]));
      act_bits_ |= 1 << l;
      slot_[l] = i;
      return true;
    }
    for (int k = 0; k < 3; ++k) {
      tm_[k][l] = 0;
      td_[k][l] = 0;
      ls_[k][l] = 0;
      left_[k][l] = kMany;
    }
    t1_a_[l] = std::numeric_limits<double>::infinity();
    lin_a_[l] = 0;
    tgt_a_[l] = -1;
    act_bits_ &= ~(1 << l);
    return false;
  }

  void toRegs() {
    tx_ = _mm256_load_pd(tm_[0]);
    ty_ = _mm256_load_pd(tm_[1]);
    tz_ = _mm256_load_pd(tm_[2]);
    t1_ = _mm256_load_pd(t1_a_);
    lin_ = loadI(lin_a_);
    tgt_ = loadI(tgt_a_);
    cx_ = loadI(left_[0]);
    cy_ = loadI(left_[1]);
    cz_ = loadI(left_[2]);
  }

  // Lane state in memory (loads, refills) and the live part in registers.
  alignas(32) double tm_[3][4], td_[3][4], t1_a_[4];
  alignas(32) std::int64_t lin_a_[4], tgt_a_[4], ls_[3][4], left_[3][4];
  std::size_t slot_[4] = {0, 0, 0, 0};
  int act_bits_ = 0, tgt_bits_ = 0, blocked_ = 0;
  __m256d tx_, ty_, tz_, t1_;
  __m256i lin_, tgt_, cx_, cy_, cz_;
};

}  // namespace

namespace {

// The starts of the walks of up to kChunk targets at once (startSegmentWalk in eight double
// lanes: the same operations, fused where it fuses, and the same selections; see the comments on
// each), ready for the lanes of WalkPacket8 to take one by one.
// GCC 12's _mm512_min_pd and friends pass _mm512_undefined_pd() (`__m512d y = y;`) as their
// unused pass-through, which -Wmaybe-uninitialized reports once inlined; the value is never read.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
struct StartChunk {
  static constexpr std::size_t kChunk = 128;
  static constexpr std::int64_t kMany = std::numeric_limits<std::int64_t>::max() / 2;
  alignas(64) double t_max[3][kChunk], t_delta[3][kChunk], t1[kChunk];
  alignas(64) std::int64_t lin_step[3][kChunk], left[3][kChunk], lin[kChunk], tgt[kChunk];
  std::uint8_t hits[kChunk];                  // 0: the segment misses the grid
  std::size_t first = 0, size = 0, next = 0;  // targets [first, first + size); next: the one to take

  // User-provided, so that `StartChunk{}` does not zero the 30 KB of arrays: compute() writes every
  // entry it hands out.
  StartChunk() {}

  // Starts of targets [first, first + count) from a.
  OCCAMVIEW_TARGET_AVX512 void compute(const OccupancyGrid& grid, const Vec3d& a, std::span<const VoxelIndex> targets,
                                       std::size_t from, const std::int64_t stride[3]) {
    first = from;
    size = std::min(kChunk, targets.size() - from);
    next = 0;
    alignas(64) double b[3][kChunk];
    for (std::size_t i = 0; i < size; ++i) {
      const Vec3d c = grid.center(targets[from + i]);  // the scalar path's call, same values
      for (int k = 0; k < 3; ++k) b[k][i] = c[k];
      tgt[i] = static_cast<std::int64_t>(grid.linear(targets[from + i]));
    }
    for (std::size_t i = size; i < (size + 7) / 8 * 8; ++i)
      for (int k = 0; k < 3; ++k) b[k][i] = a[k] + 1.0;  // padding lanes: harmless values, never taken
    const double s = grid.voxelSize();
    const Vec3d lo = grid.origin_W();
    const Vec3i n = grid.dims();
    const Vec3d hi = gridUpperCorner(grid);
    const __m512d vs = _mm512_set1_pd(s), inf = _mm512_set1_pd(std::numeric_limits<double>::infinity());
    const __m512d zero = _mm512_setzero_pd();
    for (std::size_t i = 0; i < size; i += 8) {
      __m512d d[3];
      for (int k = 0; k < 3; ++k) d[k] = _mm512_sub_pd(_mm512_load_pd(b[k] + i), _mm512_set1_pd(a[k]));
      __m512d t0 = zero, t1v = _mm512_set1_pd(1.0);
      __mmask8 miss = 0;
      for (int k = 0; k < 3; ++k) {
        // |d| < 1e-300: the axis does not clip; a outside its slab misses.
        const __m512d ad = _mm512_abs_pd(d[k]);
        const __mmask8 small = _mm512_cmp_pd_mask(ad, _mm512_set1_pd(1e-300), _CMP_LT_OQ);
        if (a[k] < lo[k] || a[k] >= hi[k]) miss |= small;
        const __m512d ta = _mm512_div_pd(_mm512_set1_pd(lo[k] - a[k]), d[k]);
        const __m512d tb = _mm512_div_pd(_mm512_set1_pd(hi[k] - a[k]), d[k]);
        // if (ta > tb) swap: the smaller is min(tb, ta) = (tb < ta ? tb : ta), the larger max(ta, tb).
        const __m512d sa = _mm512_min_pd(tb, ta), sb = _mm512_max_pd(ta, tb);
        // std::max(t0, sa) = (t0 < sa ? sa : t0) = max(sa, t0); std::min(t1, sb) = min(sb, t1).
        t0 = _mm512_mask_max_pd(t0, static_cast<__mmask8>(~small), sa, t0);
        t1v = _mm512_mask_min_pd(t1v, static_cast<__mmask8>(~small), sb, t1v);
      }
      miss |= _mm512_cmp_pd_mask(t0, t1v, _CMP_GT_OQ);
      const __m512i vlin_zero = _mm512_setzero_si512();
      __m512i vlin = vlin_zero;
      for (int k = 0; k < 3; ++k) {
        const __m512d p0 = _mm512_fmadd_pd(t0, d[k], _mm512_set1_pd(a[k]));
        const __m512d q = _mm512_div_pd(_mm512_sub_pd(p0, _mm512_set1_pd(lo[k])), vs);
        const __m512d fq = _mm512_roundscale_pd(q, _MM_FROUND_TO_NEG_INF | _MM_FROUND_NO_EXC);
        // static_cast<int>(floor(q)) clamped to [0, dims − 1] (the clipped point lies in the box, so
        // floor(q) is a small integer; a missing lane is never used).
        __m512i idx = _mm512_cvttpd_epi64(_mm512_mask_blend_pd(miss, fq, zero));
        idx = _mm512_max_epi64(_mm512_min_epi64(idx, _mm512_set1_epi64(n[k] - 1)), vlin_zero);
        const __mmask8 pos = _mm512_cmp_pd_mask(d[k], zero, _CMP_GT_OQ);
        const __mmask8 neg = _mm512_cmp_pd_mask(d[k], zero, _CMP_LT_OQ);
        const __m512d fidx = _mm512_cvtepi64_pd(idx);
        const __m512d edge = _mm512_mask_add_pd(fidx, pos, fidx, _mm512_set1_pd(1.0));  // idx + 1 or idx (exact)
        const __m512d tmax =
            _mm512_div_pd(_mm512_sub_pd(_mm512_fmadd_pd(edge, vs, _mm512_set1_pd(lo[k])), _mm512_set1_pd(a[k])), d[k]);
        const __m512d tdp = _mm512_div_pd(vs, d[k]), tdn = _mm512_div_pd(_mm512_set1_pd(-s), d[k]);
        _mm512_store_pd(t_max[k] + i, _mm512_mask_blend_pd(pos | neg, inf, tmax));
        _mm512_store_pd(t_delta[k] + i, _mm512_mask_blend_pd(pos, _mm512_mask_blend_pd(neg, inf, tdn), tdp));
        const __m512i st = _mm512_set1_epi64(stride[k]);
        _mm512_store_si512(
            lin_step[k] + i,
            _mm512_mask_blend_epi64(pos, _mm512_mask_blend_epi64(neg, vlin_zero, _mm512_sub_epi64(vlin_zero, st)), st));
        const __m512i up = _mm512_sub_epi64(_mm512_set1_epi64(n[k] - 1), idx);
        _mm512_store_si512(left[k] + i,
                           _mm512_mask_blend_epi64(pos, _mm512_mask_blend_epi64(neg, _mm512_set1_epi64(kMany), idx), up));
        vlin = _mm512_add_epi64(vlin, _mm512_mullo_epi64(idx, st));
      }
      _mm512_store_pd(t1 + i, t1v);
      _mm512_store_si512(lin + i, vlin);
      for (std::size_t l = 0; l < 8 && i + l < size; ++l) hits[i + l] = !(miss >> l & 1);
    }
  }
};

// Eight walks of firstOccupied in the eight double lanes of AVX-512 registers: WalkPacket's step
// with the same operations in the same order, where a lane that does not step keeps its values
// (a masked add) instead of adding 0.0 or 0 — the same numbers (t_max ≥ 0, so t + 0.0 = t) — and
// the answers come out as mask bits. Lanes are refilled from a StartChunk, one lane at a time,
// written into the registers by masked broadcasts (no store and reload of whole registers).
class WalkPacket8 {
 public:
  struct Shared : WalkContext {
    StartChunk chunk;  // the starts of the targets being taken
  };
  using Own = __m512i;
  OCCAMVIEW_TARGET_AVX512 static Own broadcastOwn(std::int64_t own) { return _mm512_set1_epi64(own); }

  OCCAMVIEW_TARGET_AVX512 int start(Shared& sh) {
    // The gather in step reads 8 bytes: the grid needs that many voxels (visibleFrom walks a
    // smaller one with the AVX2 packets).
    last8_ = _mm512_set1_epi64(static_cast<std::int64_t>(sh.grid.raw().size()) - 8);
    const __m512d zero = _mm512_setzero_pd();
    tx_ = ty_ = tz_ = dx_ = dy_ = dz_ = zero;
    t1_ = _mm512_set1_pd(std::numeric_limits<double>::infinity());
    lin_ = sx_ = sy_ = sz_ = _mm512_setzero_si512();
    tgt_ = _mm512_set1_epi64(-1);
    cx_ = cy_ = cz_ = _mm512_set1_epi64(kMany);
    int live = 0;
    for (int l = 0; l < 8; ++l) live += load(sh, l);
    return live;
  }

  OCCAMVIEW_TARGET_AVX512 int step(const std::uint8_t* labels, std::uint8_t occ, Own own8) {
    // The eight labels by one gather of the eight bytes at base = min(lin, n − 8) (never past the
    // array's end), each label shifted down from byte lin − base. Inert lanes read voxel 0.
    const __m512i base = _mm512_min_epi64(lin_, last8_);
    const __m512i bytes = _mm512_i64gather_epi64(base, reinterpret_cast<const long long*>(labels), 1);
    const __m512i shift = _mm512_slli_epi64(_mm512_sub_epi64(lin_, base), 3);
    const __m512i label = _mm512_and_si512(_mm512_srlv_epi64(bytes, shift), _mm512_set1_epi64(0xFF));
    const int occ_bits = _mm512_cmpeq_epi64_mask(label, _mm512_set1_epi64(occ));
    tgt_bits_ = _mm512_cmpeq_epi64_mask(lin_, tgt_);
    const int own_bits = _mm512_cmpeq_epi64_mask(lin_, own8);
    blocked_ = occ_bits & ~own_bits & ~tgt_bits_;
    const __m512d tm = _mm512_min_pd(_mm512_min_pd(tx_, ty_), tz_);
    const int beyond = _mm512_cmp_pd_mask(tm, t1_, _CMP_GT_OQ);
    const __m512d thr = _mm512_add_pd(tm, _mm512_set1_pd(1e-12));  // exactly 1e-12: 0 ≤ tm ≤ t1 ≤ 1
    const __mmask8 mx = _mm512_cmp_pd_mask(tx_, thr, _CMP_LE_OQ);
    const __mmask8 my = _mm512_cmp_pd_mask(ty_, thr, _CMP_LE_OQ);
    const __mmask8 mz = _mm512_cmp_pd_mask(tz_, thr, _CMP_LE_OQ);
    tx_ = _mm512_mask_add_pd(tx_, mx, tx_, dx_);
    ty_ = _mm512_mask_add_pd(ty_, my, ty_, dy_);
    tz_ = _mm512_mask_add_pd(tz_, mz, tz_, dz_);
    lin_ = _mm512_mask_add_epi64(lin_, mx, lin_, sx_);
    lin_ = _mm512_mask_add_epi64(lin_, my, lin_, sy_);
    lin_ = _mm512_mask_add_epi64(lin_, mz, lin_, sz_);
    const __m512i one = _mm512_set1_epi64(1);
    cx_ = _mm512_mask_sub_epi64(cx_, mx, cx_, one);  // steps left before the grid's edge
    cy_ = _mm512_mask_sub_epi64(cy_, my, cy_, one);
    cz_ = _mm512_mask_sub_epi64(cz_, mz, cz_, one);
    const int out = _mm512_movepi64_mask(_mm512_or_si512(_mm512_or_si512(cx_, cy_), cz_));
    return (tgt_bits_ | blocked_ | beyond | out) & act_bits_;
  }

  OCCAMVIEW_TARGET_AVX512 int finish(Shared& sh, int ended) {
    int lost = 0;
    for (int l = 0; l < 8; ++l) {
      if (!(ended >> l & 1)) continue;
      // In firstOccupied's order: the target, then an occupied voxel, then the end or the grid's edge.
      sh.visible[slot_[l]] = (tgt_bits_ >> l & 1) ? 1 : (blocked_ >> l & 1) ? 0 : 1;
      if (!load(sh, l)) --lost;
    }
    return lost;
  }

 private:
  static constexpr std::int64_t kMany = StartChunk::kMany;
  OCCAMVIEW_TARGET_AVX512 static void setd(__m512d& r, __mmask8 m, double v) {
    r = _mm512_mask_broadcastsd_pd(r, m, _mm_set_sd(v));
  }
  OCCAMVIEW_TARGET_AVX512 static void seti(__m512i& r, __mmask8 m, std::int64_t v) { r = _mm512_mask_set1_epi64(r, m, v); }

  // Lane l takes the next target that needs a walk, or becomes inert (no motion, reading voxel 0,
  // never reported) when none is left.
  OCCAMVIEW_TARGET_AVX512 bool load(Shared& sh, int l) {
    const auto m = static_cast<__mmask8>(1u << l);
    StartChunk& c = sh.chunk;
    while (true) {
      if (c.next == c.size) {
        const std::size_t from = c.first + c.size;
        if (from >= sh.targets.size()) break;
        c.compute(sh.grid, sh.a, sh.targets, from, sh.stride);
      }
      const std::size_t j = c.next++;
      if (!c.hits[j]) {
        sh.visible[c.first + j] = 1;  // the segment misses the grid: outside reads unknown, nothing blocks
        continue;
      }
      setd(tx_, m, c.t_max[0][j]);
      setd(ty_, m, c.t_max[1][j]);
      setd(tz_, m, c.t_max[2][j]);
      setd(dx_, m, c.t_delta[0][j]);
      setd(dy_, m, c.t_delta[1][j]);
      setd(dz_, m, c.t_delta[2][j]);
      seti(sx_, m, c.lin_step[0][j]);
      seti(sy_, m, c.lin_step[1][j]);
      seti(sz_, m, c.lin_step[2][j]);
      seti(cx_, m, c.left[0][j]);
      seti(cy_, m, c.left[1][j]);
      seti(cz_, m, c.left[2][j]);
      setd(t1_, m, c.t1[j]);
      seti(lin_, m, c.lin[j]);
      seti(tgt_, m, c.tgt[j]);
      act_bits_ |= 1 << l;
      slot_[l] = c.first + j;
      return true;
    }
    for (__m512d* r : {&tx_, &ty_, &tz_, &dx_, &dy_, &dz_}) setd(*r, m, 0.0);
    for (__m512i* r : {&sx_, &sy_, &sz_, &lin_}) seti(*r, m, 0);
    for (__m512i* r : {&cx_, &cy_, &cz_}) seti(*r, m, kMany);
    setd(t1_, m, std::numeric_limits<double>::infinity());
    seti(tgt_, m, -1);
    act_bits_ &= ~(1 << l);
    return false;
  }

  std::size_t slot_[8] = {0, 0, 0, 0, 0, 0, 0, 0};
  int act_bits_ = 0, tgt_bits_ = 0, blocked_ = 0;
  __m512d tx_, ty_, tz_, dx_, dy_, dz_, t1_;
  __m512i lin_, tgt_, sx_, sy_, sz_, cx_, cy_, cz_;
  __m512i last8_;  // n − 8: the last start of an 8-byte read inside the label array
};

#pragma GCC diagnostic pop

// Two packets side by side: one walk's step is a chain of ~20 cycles of dependent latency (min,
// add, compare, add), so the independent walks of both keep the core busy. Always inlined, so the
// packet's members inline into the caller compiled for the packet's instruction set (and no
// AVX-512 value crosses a call: GCC's -Wpsabi note on the unused out-of-line form does not apply).
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wpsabi"
template <typename Packet>
[[gnu::always_inline]] inline void walkAll(typename Packet::Shared& sh) {
  const std::uint8_t* labels = sh.grid.raw().data();
  const auto occ = static_cast<std::uint8_t>(VoxelState::kOccupied);
  const typename Packet::Own own = Packet::broadcastOwn(sh.own);
  Packet p0, p1;
  int live0 = p0.start(sh);
  int live1 = p1.start(sh);
  while (live0 + live1 > 0) {
    const int e0 = p0.step(labels, occ, own);
    const int e1 = p1.step(labels, occ, own);
    if (e0) live0 += p0.finish(sh, e0);
    if (e1) live1 += p1.finish(sh, e1);
  }
}
#pragma GCC diagnostic pop

// 2 × 4 walks.
void visibleFromAvx2(const OccupancyGrid& grid, const Vec3d& a, std::span<const VoxelIndex> targets, std::uint8_t* visible) {
  WalkPacket::Shared sh{WalkContext(grid, a, targets, visible)};
  walkAll<WalkPacket>(sh);
}

#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
// 2 × 8 walks.
OCCAMVIEW_TARGET_AVX512 void visibleFromAvx512(const OccupancyGrid& grid, const Vec3d& a, std::span<const VoxelIndex> targets,
                                               std::uint8_t* visible) {
#if defined(__clang__)
  // Clang (the fuzz build only; the product is built with GCC) rejects AVX-512 values in the
  // always-inline walkAll, which carries no target attribute: the AVX2 walks give the same answers.
  visibleFromAvx2(grid, a, targets, visible);
#else
  WalkPacket8::Shared sh{WalkContext(grid, a, targets, visible)};
  walkAll<WalkPacket8>(sh);
#endif
}
#pragma GCC diagnostic pop

}  // namespace

void visibleFrom(const OccupancyGrid& grid, const Vec3d& a, std::span<const VoxelIndex> targets, std::uint8_t* visible,
                 SimdLevel level) {
  // (The AVX-512 packets gather 8 bytes of labels at a time: a grid of fewer voxels takes AVX2.)
  if (level == SimdLevel::kAvx512 && simdLevel() == SimdLevel::kAvx512 && grid.raw().size() >= 8) {
    visibleFromAvx512(grid, a, targets, visible);
  } else {
    visibleFromAvx2(grid, a, targets, visible);
  }
}

void visibleFrom(const OccupancyGrid& grid, const Vec3d& a, std::span<const VoxelIndex> targets, std::uint8_t* visible) {
  visibleFrom(grid, a, targets, visible, simdLevel());
}

}  // namespace occamview
