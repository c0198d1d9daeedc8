// The main() of every benchmark program: Google Benchmark's, after the allocator setting the CLI
// and the Mapper use, so timings reflect how the product runs.

#include <benchmark/benchmark.h>

#include "occamview/core/memory.h"
#include "occamview/core/simd.h"

int main(int argc, char** argv) {
  occamview::keepLargeAllocationsInHeap();
  benchmark::AddCustomContext("simd", occamview::toString(occamview::simdLevel()));  // the kernels the run used
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
