#include "occamview/core/json_io.h"

#include <fstream>
#include <string>

#include "occamview/core/error.h"
#include "occamview/core/file_io.h"

namespace occamview {

nlohmann::json readJsonFile(const std::string& path) {
  requireRegularFile(path, "file");
  std::ifstream in(path);
  if (!in) throw IoError("cannot read " + path);
  try {
    return nlohmann::json::parse(in);
  } catch (const nlohmann::json::exception& e) {  // a syntax error, or a number out of range
    throw FormatError(path + ": not valid JSON: " + e.what());
  }
}

std::vector<nlohmann::json> readJsonLines(const std::string& path) {
  requireRegularFile(path, "file");
  std::ifstream in(path);
  if (!in) throw IoError("cannot read " + path);
  std::vector<nlohmann::json> out;
  int n = 0;
  for (std::string line; std::getline(in, line);) {
    ++n;
    if (line.empty()) continue;
    try {
      out.push_back(nlohmann::json::parse(line));
    } catch (const nlohmann::json::exception& e) {
      throw FormatError(path + ": line " + std::to_string(n) + " is not JSON: " + e.what());
    }
  }
  return out;
}

}  // namespace occamview
