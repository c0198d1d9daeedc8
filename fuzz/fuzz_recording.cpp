// The files of a recorded RGB-D sequence (occamview replay): the camera file, a frame list
// (rgb.txt / depth.txt) and an exact PFM depth, each fed the same bytes.
#include <cmath>

#include "fuzz_util.h"
#include "occamview/core/error.h"
#include "occamview/episode/recording.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = occamview::fuzz::writeScratch("recording.bin", data, size);
  try {
    const auto c = occamview::readRecordingCamera(path);
    if (!(c.camera.width > 0 && c.camera.height > 0 && c.depth_scale >= 0)) __builtin_trap();
  } catch (const occamview::Error&) {
  }
  try {
    for (const auto& s : occamview::readStampedFiles(path))
      if (!std::isfinite(s.t) || s.file.empty()) __builtin_trap();
  } catch (const occamview::Error&) {
  }
  try {
    const occamview::DepthImage d = occamview::readPfm(path);
    if (d.width() <= 0 || d.height() <= 0) __builtin_trap();
    for (const float v : d.values())
      if (!(v >= 0.f) || !std::isfinite(v)) __builtin_trap();
  } catch (const occamview::Error&) {
  }
  return 0;
}
