#include "occamview/episode/planning_log.h"

#include <filesystem>

#include "occamview/core/error.h"
#include "occamview/core/json_io.h"

namespace occamview {

std::vector<nlohmann::json> readPlanningLog(const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::exists(std::filesystem::symlink_status(path, ec))) return {};
  std::vector<nlohmann::json> lines = readJsonLines(path);  // a line that is not JSON: FormatError with its number
  for (std::size_t i = 0; i < lines.size(); ++i) {
    if (!lines[i].is_object()) {
      throw FormatError(path + ": a line (step " + std::to_string(i + 1) + ") is " + lines[i].type_name() +
                        ", not a JSON object of one planning step");
    }
  }
  return lines;
}

}  // namespace occamview
