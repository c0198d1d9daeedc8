// Zip archives (the Sweet Home 3D jar, .sh3d homes) and the Java class constant pools read from them.
#include "fuzz_util.h"
#include "occamview/core/error.h"
#include "occamview/scene/zip_archive.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace occamview;
  try {
    javaClassUtf8Constants(fuzz::text(data, size), "fuzz.class");
  } catch (const Error&) {
  }
  const std::string path = fuzz::writeScratch("fuzz.zip", data, size);
  try {
    const ZipArchive zip(path);
    for (const auto& name : zip.list()) {
      try {
        const std::string bytes = zip.read(name);
        if (name.size() > 6 && name.compare(name.size() - 6, 6, ".class") == 0) javaClassUtf8Constants(bytes, name);
      } catch (const Error&) {
      }
    }
  } catch (const Error&) {
  }
  return 0;
}
