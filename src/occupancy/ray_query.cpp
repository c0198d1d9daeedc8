#include "occamview/occupancy/ray_query.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <immintrin.h>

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

namespace {

// Four walks of firstOccupied in the four double lanes of AVX2 registers. Each lane does the
// scalar step with the same operations in the same order (min, + 1e-12, <=, add of t_delta or
// of 0), so its values are those of the scalar walk bit for bit. Per axis a lane also counts the
// steps it may still take before leaving the grid (the scalar walk's bounds test on idx).
class WalkPacket {
 public:
  struct Shared {
    const OccupancyGrid& grid;
    const Vec3d& a;
    std::span<const VoxelIndex> targets;
    std::uint8_t* visible;
    std::int64_t stride[3];
    std::int64_t own;
    std::size_t next = 0;
  };

  /// Fills every lane; the number of lanes that hold a walk.
  int start(Shared& sh) {
    int live = 0;
    for (int l = 0; l < 4; ++l) live += load(sh, l);
    toRegs();
    return live;
  }

  /// Checks the current voxel of every lane and steps; the lanes whose walk ended (bits).
  int step(const std::uint8_t* labels, std::uint8_t occ, __m256i own4) {
    alignas(32) std::int64_t at[4];
    _mm256_store_si256(reinterpret_cast<__m256i*>(at), lin_);
    const int occ_bits = (labels[at[0]] == occ) | (labels[at[1]] == occ) << 1 | (labels[at[2]] == occ) << 2 |
                         (labels[at[3]] == occ) << 3;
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

void visibleFrom(const OccupancyGrid& grid, const Vec3d& a, std::span<const VoxelIndex> targets, std::uint8_t* visible) {
  // Two packets of four walks: one walk's step is a chain of ~20 cycles of dependent latency
  // (min, add, compare, add), so eight independent walks side by side keep the core busy.
  const Vec3i dims = grid.dims();
  const VoxelIndex own_v = grid.voxelAt(a);
  WalkPacket::Shared sh{grid, a, targets, visible,
                        {1, dims.x(), static_cast<std::int64_t>(dims.x()) * dims.y()},
                        grid.inBounds(own_v) ? static_cast<std::int64_t>(grid.linear(own_v)) : -1};
  const std::uint8_t* labels = grid.raw().data();
  const auto occ = static_cast<std::uint8_t>(VoxelState::kOccupied);
  const __m256i own4 = _mm256_set1_epi64x(sh.own);
  WalkPacket p0, p1;
  int live0 = p0.start(sh);
  int live1 = p1.start(sh);
  while (live0 + live1 > 0) {
    const int e0 = p0.step(labels, occ, own4);
    const int e1 = p1.step(labels, occ, own4);
    if (e0) live0 += p0.finish(sh, e0);
    if (e1) live1 += p1.finish(sh, e1);
  }
}

}  // namespace occamview
