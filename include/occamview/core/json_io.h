#pragma once
// Reading a JSON file, with errors that name it.

#include <string>

#include <nlohmann/json.hpp>

namespace occamview {

/// Throws IoError when the file cannot be opened and FormatError (with the parser's message and
/// position) when it is not valid JSON.
nlohmann::json readJsonFile(const std::string& path);

}  // namespace occamview
