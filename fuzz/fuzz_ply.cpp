// PLY: the native reader and the mesh import path on top of it (scene import mesh, add-prop).
#include "fuzz_util.h"
#include "occamview/core/error.h"
#include "occamview/core/ply_io.h"
#include "occamview/scene/mesh.h"
#include "occamview/scene/scene_io.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  try {
    const occamview::PlyData ply = occamview::parsePly(occamview::fuzz::text(data, size), "fuzz.ply");
    std::vector<std::int64_t> ids;
    const occamview::Mesh m = occamview::meshFromPly(ply, "fuzz.ply", &ids);
    m.validate("fuzz.ply");
  } catch (const occamview::Error&) {
  }
  return 0;
}
