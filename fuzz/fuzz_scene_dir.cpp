// The scene directory's JSON: scene.json and objects.json (input: the two texts split at the first
// NUL byte), read with a fixed valid mesh.ply.
#include <cstring>

#include "fuzz_util.h"
#include "occamview/core/error.h"
#include "occamview/scene/primitives.h"
#include "occamview/scene/scene_io.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  namespace fs = std::filesystem;
  static const fs::path dir = [] {
    const fs::path d = occamview::fuzz::scratchDir() / "scene";
    occamview::writeSceneDir(occamview::makeBoxRoom(), d.string(), true);
    return d;
  }();
  const auto* nul = static_cast<const std::uint8_t*>(std::memchr(data, 0, size));
  const std::size_t a = nul ? static_cast<std::size_t>(nul - data) : size;
  std::ofstream(dir / "scene.json", std::ios::trunc).write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(a));
  if (nul) {
    std::ofstream(dir / "objects.json", std::ios::trunc)
        .write(reinterpret_cast<const char*>(nul + 1), static_cast<std::streamsize>(size - a - 1));
  }
  try {
    occamview::readSceneDir(dir.string());
  } catch (const occamview::Error&) {
  }
  return 0;
}
