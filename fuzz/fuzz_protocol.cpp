// Experiment protocols (sweep, report): the YAML, the names, the embedded configs.
#include "fuzz_util.h"
#include "occamview/core/error.h"
#include "occamview/experiment/protocol.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = occamview::fuzz::writeScratch("protocol.yaml", data, size);
  try {
    const occamview::Protocol p = occamview::loadProtocol(path);
    for (const auto& e : occamview::expandGrid(p)) (void)e.relativeDir(p);
  } catch (const occamview::Error&) {
  }
  return 0;
}
