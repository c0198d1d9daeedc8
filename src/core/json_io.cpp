#include "occamview/core/json_io.h"

#include <fstream>

#include "occamview/core/error.h"

namespace occamview {

nlohmann::json readJsonFile(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw IoError("cannot read " + path);
  try {
    return nlohmann::json::parse(in);
  } catch (const nlohmann::json::exception& e) {  // a syntax error, or a number out of range
    throw FormatError(path + ": not valid JSON: " + e.what());
  }
}

}  // namespace occamview
