#include "occamview/core/simd.h"

#include <cstdlib>
#include <string>

#include "occamview/core/error.h"

namespace occamview {

SimdLevel simdLevel() {
  static const SimdLevel level = [] {
    const bool has512 = __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512vl") &&
                        __builtin_cpu_supports("avx512dq") && __builtin_cpu_supports("avx512bw");
    const char* env = std::getenv("OCCAMVIEW_SIMD");
    const std::string want = env ? env : "auto";
    if (want == "avx2") return SimdLevel::kAvx2;
    if (want != "auto" && want != "avx512") {
      throw ConfigError("OCCAMVIEW_SIMD: '" + want + "' is not auto, avx2 or avx512");
    }
    return has512 ? SimdLevel::kAvx512 : SimdLevel::kAvx2;  // avx512 without the CPU falls back
  }();
  return level;
}

const char* toString(SimdLevel l) { return l == SimdLevel::kAvx512 ? "avx512" : "avx2"; }

}  // namespace occamview
