// Sweet Home 3D Home.xml.
#include "fuzz_util.h"
#include "occamview/core/error.h"
#include "occamview/scene/sh3d_home.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  try {
    occamview::sh3d::parseHomeXml(occamview::fuzz::text(data, size), "fuzz.xml");
  } catch (const occamview::Error&) {
  }
  return 0;
}
