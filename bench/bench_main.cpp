// The main() of every benchmark program: Google Benchmark's, after the allocator setting the CLI
// and the Mapper use, so timings reflect how the product runs.

#include <benchmark/benchmark.h>

#include "occamview/core/memory.h"

int main(int argc, char** argv) {
  occamview::keepLargeAllocationsInHeap();
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
