#pragma once
// Reading a JSON file, with errors that name it.

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace occamview {

/// Throws IoError when the file cannot be opened and FormatError (with the parser's message and
/// position) when it is not valid JSON.
nlohmann::json readJsonFile(const std::string& path);

/// A JSON-lines file (planning.jsonl, planning_scene.jsonl): one value per non-empty line.
/// Throws IoError when it cannot be opened and FormatError naming the file and line otherwise.
std::vector<nlohmann::json> readJsonLines(const std::string& path);

}  // namespace occamview
