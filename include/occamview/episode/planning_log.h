#pragma once
// The one reader of a run directory's planning logs, planning.jsonl and planning_scene.jsonl
// (docs/episode.md): what `compare`, `report`, the floor analysis and `view` read of each step.

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace occamview {

/// Every line of the log as a JSON object, in order. A line cut mid-way (an interrupted writer, a
/// truncated copy) or any other line that is not a JSON object is a FormatError naming the file
/// and the line: a step is never silently left out. A missing file is an empty log (a run that
/// made no planning step); anything else that cannot be read is an IoError.
std::vector<nlohmann::json> readPlanningLog(const std::string& path);

}  // namespace occamview
