#include "occamview/core/memory.h"

#include <malloc.h>

#include <mutex>

namespace occamview {

void keepLargeAllocationsInHeap() {
  static std::once_flag once;
  std::call_once(once, [] {
    mallopt(M_MMAP_THRESHOLD, 1 << 30);
    mallopt(M_TRIM_THRESHOLD, static_cast<int>(0x7fffffff));
  });
}

}  // namespace occamview
