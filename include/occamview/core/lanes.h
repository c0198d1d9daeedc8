#pragma once
// The project's one idiom for explicit vector code: GCC vector types of W lanes (Lanes<T, W>), with
// fused multiply-adds where the code says so (mulAdd; the project builds with -ffp-contract=off)
// and a table-free 2^x (exp2Reduced). A kernel is written once as a template on W and compiled for
// 8 float lanes (AVX2, the baseline), 16 (AVX-512, in a function marked OCCAMVIEW_TARGET_AVX512 and
// called when simdLevel() says so) and one double lane (the gradient tests). Loops that GCC
// vectorises by itself use `#pragma omp simd` instead (the proxy coverage's grown tests, the
// projection).

#include <immintrin.h>

#include <bit>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <type_traits>

namespace occamview::simd {

// a·b + c with one rounding, on a float, a double or a GCC vector of them. The project builds with
// -ffp-contract=off (results must not depend on inlining), so the kernels say where they fuse. On
// 8 float lanes one vfmadd; elsewhere std::fma per lane (the AVX-512 copies: GCC makes the lanes
// one vector fma; the double lane: the gradient tests).
template <typename F>
[[gnu::always_inline]] inline F mulAdd(const F& a, const F& b, const F& c) {
  if constexpr (std::is_floating_point_v<F>) {
    return std::fma(a, b, c);
  } else if constexpr (sizeof(F) == 32 && std::is_same_v<std::remove_cvref_t<decltype(a[0])>, float>) {
    return std::bit_cast<F>(_mm256_fmadd_ps(std::bit_cast<__m256>(a), std::bit_cast<__m256>(b), std::bit_cast<__m256>(c)));
  } else {
    F r;
    for (int l = 0; l < static_cast<int>(sizeof(F) / sizeof(a[0])); ++l) r[l] = std::fma(a[l], b[l], c[l]);
    return r;
  }
}
// c − a·b with one rounding.
template <typename F>
[[gnu::always_inline]] inline F negMulAdd(const F& a, const F& b, const F& c) {
  return mulAdd(F{} - a, b, c);
}

// 2^f ≈ 1 + f·(c0 + f·(c1 + f·(c2 + f·(c3 + f·c4)))) on |f| ≤ ½: a near-minimax fit of relative
// error (Lawson-weighted least squares on Chebyshev nodes, the constant held at 1 so that 2^0 = 1
// exactly); 9.2e-8 relative in exact arithmetic, under 1.7e-7 evaluated in float (degree-6 Taylor:
// 1.2e-7 and one multiply-add more).
constexpr float kExp2Poly[5] = {6.931469776e-01f, 2.402224208e-01f, 5.550733749e-02f, 9.671512770e-03f, 1.326472534e-03f};

// 2^t for t in [−125, 127] (results stay normal), on a float or a vector of floats F with Int its
// same-size integer type: t = n + f with n = round(t) (the 1.5·2²³ shift: t + shift holds n in its
// low mantissa bits) and |f| ≤ ½; 2^f by kExp2Poly in Estrin's scheme, (1 + c0 f) + f²·((c1 + c2 f)
// + f²·(c3 + c4 f)), one multiply more than Horner's and half its latency; n added to the exponent
// field (bits(y) = bits(shift) + n and bits(shift) << 23 = 0 mod 2³², so bits(y) << 23 = n << 23).
// No table, no branch, no library call: the one exp of the float kernels, the projection and the
// coverage terms.
template <typename F, typename Int>
[[gnu::always_inline]] inline F exp2Reduced(const F& t) {
  constexpr float kShift = 12582912.f;
  const F y = t + kShift;
  const F f = t - (y - kShift);
  const F f2 = f * f;
  auto k = [](float v) { return F{} + v; };  // a constant in every lane
  const F p = mulAdd(f2, mulAdd(f2, mulAdd(f, k(kExp2Poly[4]), k(kExp2Poly[3])), mulAdd(f, k(kExp2Poly[2]), k(kExp2Poly[1]))),
                     mulAdd(f, k(kExp2Poly[0]), k(1.f)));
  return std::bit_cast<F>(std::bit_cast<Int>(p) + (std::bit_cast<Int>(y) << 23));
}

// W lanes of T as one GCC vector type, with the few operations the kernels need where GCC's own
// code for the generic operator is slower (min, max, select, any on 8 float lanes) or missing
// (exp2). Lane masks are integer vectors (0 or −1 per lane); on AVX-512 the compiler turns them
// into mask registers.
template <typename T, int W>
struct Lanes {
  using V [[gnu::vector_size(W * sizeof(T))]] = T;
  using I [[gnu::vector_size(W * sizeof(T))]] = std::conditional_t<sizeof(T) == 4, std::int32_t, std::int64_t>;
  [[gnu::always_inline]] static V load(const T* p) {
    V v;
    std::memcpy(&v, p, sizeof v);
    return v;
  }
  [[gnu::always_inline]] static void store(T* p, const V& v) { std::memcpy(p, &v, sizeof v); }
  static constexpr bool kAvx2 = sizeof(T) == 4 && W == 8;
  [[gnu::always_inline]] static V min(const V& a, const V& b) {
    // (On 8 lanes GCC 12 makes a < b ? a : b with b = 0 a compare and an and: vminps is one.)
    if constexpr (kAvx2)
      return std::bit_cast<V>(_mm256_min_ps(std::bit_cast<__m256>(a), std::bit_cast<__m256>(b)));
    else
      return a < b ? a : b;
  }
  [[gnu::always_inline]] static V max(const V& a, const V& b) {
    if constexpr (kAvx2)
      return std::bit_cast<V>(_mm256_max_ps(std::bit_cast<__m256>(a), std::bit_cast<__m256>(b)));
    else
      return a > b ? a : b;
  }
  /// m ? a : b for a lane mask m (0 or −1 per lane). On 8 float lanes one blend on the sign bits;
  /// GCC's own select on an integer vector first tests it against 0 (two more compares).
  [[gnu::always_inline]] static V select(const I& m, const V& a, const V& b) {
    if constexpr (kAvx2) {
      return std::bit_cast<V>(_mm256_blendv_ps(std::bit_cast<__m256>(b), std::bit_cast<__m256>(a), std::bit_cast<__m256>(m)));
    } else {
      return m ? a : b;
    }
  }
  /// m ? a : 0 for a lane mask m.
  [[gnu::always_inline]] static V keep(const I& m, const V& a) { return std::bit_cast<V>(m & std::bit_cast<I>(a)); }
  /// Whether any lane of v is nonzero: one test on 8 float lanes.
  [[gnu::always_inline]] static bool any(const I& v) {
    if constexpr (kAvx2) {
      const __m256i b = std::bit_cast<__m256i>(v);
      return !_mm256_testz_si256(b, b);
    } else {
      bool r = false;
      for (int l = 0; l < W; ++l) r |= v[l] != 0;
      return r;
    }
  }
  [[gnu::always_inline]] static std::int64_t sum(const I& v) {
    std::int64_t s = 0;
    for (int l = 0; l < W; ++l) s += v[l];
    return s;
  }
  [[gnu::always_inline]] static T sum(const V& v) {
    T s = 0;
    for (int l = 0; l < W; ++l) s += v[l];
    return s;
  }
  /// out[i] = sum(v[i]) for i < W: the same additions in the same order (lane 0 first, from 0), so
  /// the same values. On 8 float lanes the vectors are transposed (24 shuffles) and the sums run
  /// as 8 vector adds, instead of 8 chains of extracts and scalar adds.
  [[gnu::always_inline]] static void sums(const V* v, T* out) {
    if constexpr (kAvx2) {
      auto lo = [](const V& a, const V& b) { return __builtin_shufflevector(a, b, 0, 8, 1, 9, 4, 12, 5, 13); };
      auto hi = [](const V& a, const V& b) { return __builtin_shufflevector(a, b, 2, 10, 3, 11, 6, 14, 7, 15); };
      auto lo2 = [](const V& a, const V& b) { return __builtin_shufflevector(a, b, 0, 1, 8, 9, 4, 5, 12, 13); };
      auto hi2 = [](const V& a, const V& b) { return __builtin_shufflevector(a, b, 2, 3, 10, 11, 6, 7, 14, 15); };
      auto lo4 = [](const V& a, const V& b) { return __builtin_shufflevector(a, b, 0, 1, 2, 3, 8, 9, 10, 11); };
      auto hi4 = [](const V& a, const V& b) { return __builtin_shufflevector(a, b, 4, 5, 6, 7, 12, 13, 14, 15); };
      // Pairs of vectors interleaved, then pairs of pairs, then halves: r[l] holds lane l of each.
      const V t0 = lo(v[0], v[1]), t1 = hi(v[0], v[1]), t2 = lo(v[2], v[3]), t3 = hi(v[2], v[3]);
      const V t4 = lo(v[4], v[5]), t5 = hi(v[4], v[5]), t6 = lo(v[6], v[7]), t7 = hi(v[6], v[7]);
      const V u0 = lo2(t0, t2), u1 = hi2(t0, t2), u2 = lo2(t1, t3), u3 = hi2(t1, t3);
      const V u4 = lo2(t4, t6), u5 = hi2(t4, t6), u6 = lo2(t5, t7), u7 = hi2(t5, t7);
      const V r[8] = {lo4(u0, u4), lo4(u1, u5), lo4(u2, u6), lo4(u3, u7), hi4(u0, u4), hi4(u1, u5), hi4(u2, u6), hi4(u3, u7)};
      V s{};
#pragma GCC unroll 8
      for (int l = 0; l < 8; ++l) s += r[l];
      store(out, s);
    } else {
      for (int i = 0; i < W; ++i) out[i] = sum(v[i]);
    }
  }
  /// 2^t for t in [−64, 0]: exp2Reduced for float, std::exp2 for double.
  [[gnu::always_inline]] static V exp2(const V& t) {
    if constexpr (sizeof(T) == 4) {
      return exp2Reduced<V, I>(t);
    } else {
      V r;
      for (int l = 0; l < W; ++l) r[l] = std::exp2(t[l]);
      return r;
    }
  }
};

}  // namespace occamview::simd
