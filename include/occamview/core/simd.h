#pragma once

namespace occamview {

/// The instruction set of the vector kernels (the rasteriser's float pixel loops, the proxy
/// coverage's bound kernel): AVX2 + FMA (the baseline every target is built for) or AVX-512,
/// chosen once at run time from the CPU (F, VL, DQ and BW); OCCAMVIEW_SIMD=avx2 forces the baseline
/// (to compare), OCCAMVIEW_SIMD=avx512 asks for AVX-512 where the CPU has it (else the baseline).
/// Any other value is a ConfigError naming it. Every kernel gives the same results at both levels
/// unless its documentation says otherwise.
enum class SimdLevel { kAvx2, kAvx512 };
SimdLevel simdLevel();
const char* toString(SimdLevel level);

/// Marks a function compiled for AVX-512 (F, VL, DQ and BW, the set simdLevel() checks): the
/// AVX-512 copy of a kernel, called only when simdLevel() is kAvx512.
#define OCCAMVIEW_TARGET_AVX512 __attribute__((target("avx512f,avx512vl,avx512dq,avx512bw")))

}  // namespace occamview
