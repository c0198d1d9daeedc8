#include "occamview/core/file_io.h"

#include <unistd.h>

#include <atomic>
#include <filesystem>
#include <fstream>

#include "occamview/core/error.h"

namespace occamview {

std::string uniqueTempPath(const std::string& path) {
  static std::atomic<unsigned long> counter{0};
  return path + ".tmp." + std::to_string(static_cast<long>(getpid())) + "." + std::to_string(counter++);
}

void writeFileAtomically(const std::string& path, std::string_view bytes) {
  const std::string tmp = uniqueTempPath(path);
  {
    std::ofstream f(tmp, std::ios::binary | std::ios::trunc);
    if (!f) throw IoError("cannot open " + tmp + " for writing");
    f.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    f.flush();
    if (!f) {
      f.close();
      std::filesystem::remove(tmp);
      throw IoError("writing " + path + " failed");
    }
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) {
    std::filesystem::remove(tmp, ec);
    throw IoError("cannot rename " + tmp + " to " + path);
  }
}

}  // namespace occamview
