// One reply line of an external detector, masks included (an 8 × 6 frame).
#include "fuzz_util.h"
#include "occamview/core/error.h"
#include "occamview/objects/external_detector.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  try {
    std::vector<std::string> dropped;
    for (const auto& d : occamview::parseDetectorReply(occamview::fuzz::text(data, size), 0.25, &dropped, 8, 6)) {
      if (!(d.score >= 0.25f && d.score <= 1.f && d.x1 > d.x0 && d.y1 > d.y0)) __builtin_trap();
      if (!d.mask.empty() && (d.mask.size() != 48 || d.mask_width != 8 || d.mask_height != 6)) __builtin_trap();
    }
  } catch (const occamview::Error&) {
  }
  return 0;
}
