#pragma once

namespace occamview {

/// Keeps large freed blocks in the heap instead of returning them to the OS (glibc mallopt:
/// mmap threshold 1 GiB, trim threshold 4 GiB). The mapping loop allocates and frees tens of MB of
/// per-iteration buffers; with glibc's defaults each one is a fresh mmap and page-faults on first
/// touch, which cost ~40 % of a render here. Process-wide and idempotent; called by Mapper, the
/// CLI and the benchmarks. Memory the process no longer uses stays reserved until exit.
void keepLargeAllocationsInHeap();

}  // namespace occamview
