// Planning dumps (select --dump, selection_bench).
#include "fuzz_util.h"
#include "occamview/core/error.h"
#include "occamview/episode/planning_dump.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = occamview::fuzz::writeScratch("step.json", data, size);
  try {
    occamview::loadPlanningDump(path);
  } catch (const occamview::Error&) {
  }
  return 0;
}
