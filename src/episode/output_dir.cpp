#include "occamview/episode/output_dir.h"

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "occamview/core/error.h"
#include "occamview/core/file_io.h"
#include "occamview/core/json_io.h"
#include "occamview/episode/episode.h"

namespace occamview {

namespace fs = std::filesystem;

namespace {

constexpr int kMarkerVersion = 1;

// '*' matches any run of characters (none included); everything else matches itself.
bool globMatch(const std::string& pattern, const std::string& name) {
  std::size_t p = 0, n = 0, star = std::string::npos, mark = 0;
  while (n < name.size()) {
    if (p < pattern.size() && pattern[p] == '*') {
      star = p++;
      mark = n;
    } else if (p < pattern.size() && pattern[p] == name[n]) {
      ++p;
      ++n;
    } else if (star != std::string::npos) {
      p = star + 1;
      n = ++mark;
    } else {
      return false;
    }
  }
  while (p < pattern.size() && pattern[p] == '*') ++p;
  return p == pattern.size();
}

// The temporary names of writeFileAtomically ("NAME.tmp.PID.N") and of the directory swaps
// ("NAME.tmp-N", "NAME.old-N") that an interrupted command may leave.
bool isTempName(const std::string& name) {
  auto digitsFrom = [&](std::size_t i, bool dots) {
    if (i >= name.size()) return false;
    for (; i < name.size(); ++i) {
      if (!std::isdigit(static_cast<unsigned char>(name[i])) && !(dots && name[i] == '.')) return false;
    }
    return true;
  };
  const auto tmp = name.rfind(".tmp.");
  if (tmp != std::string::npos && tmp > 0 && digitsFrom(tmp + 5, true)) return true;
  for (const char* tag : {".tmp-", ".old-"}) {
    const auto at = name.rfind(tag);
    if (at != std::string::npos && at > 0 && digitsFrom(at + 5, false)) return true;
  }
  return false;
}

// Whether `entry` (a top-level entry of the output directory, or one inside an owned
// subdirectory) is one the command writes. A pattern ending in '/' owns a directory whose
// entries are all owned by the same list (the frames of `render --poses`).
bool owned(const fs::path& entry, const OutputDirKind& kind, int depth = 0) {
  const std::string name = entry.filename().string();
  if (name == outputMarkerName(kind) || isTempName(name)) return true;
  std::error_code ec;
  const bool dir = fs::is_directory(fs::symlink_status(entry, ec));
  for (const auto& pat : kind.owned) {
    if (!pat.empty() && pat.back() == '/') {
      if (!dir || depth > 0 || !globMatch(pat.substr(0, pat.size() - 1), name)) continue;
      bool all = true;
      for (const auto& e : fs::directory_iterator(entry, ec)) all = all && owned(e.path(), kind, depth + 1);
      if (all && !ec) return true;
    } else if (globMatch(pat, name)) {
      return true;
    }
  }
  return false;
}

}  // namespace

std::string listNames(const std::vector<std::string>& names) {
  std::string s;
  const std::size_t shown = std::min<std::size_t>(names.size(), 10);
  for (std::size_t i = 0; i < shown; ++i) s += (i ? ", " : "") + names[i];
  if (names.size() > shown) s += " and " + std::to_string(names.size() - shown) + " more";
  return s;
}

std::vector<std::string> foreignEntries(const std::string& dir, const OutputDirKind& kind) {
  std::error_code ec;
  std::vector<std::string> others;
  for (const auto& e : fs::directory_iterator(dir, ec)) {
    if (!owned(e.path(), kind)) others.push_back(e.path().filename().string() + (e.is_directory(ec) ? "/" : ""));
  }
  if (ec) throw IoError("cannot list " + dir + ": " + ec.message());
  std::sort(others.begin(), others.end());
  return others;
}

std::string outputMarkerName(const OutputDirKind& kind) { return "occamview-" + kind.kind + ".json"; }

bool isOutputDir(const std::string& dir, const OutputDirKind& kind) {
  const fs::path marker = fs::path(dir) / outputMarkerName(kind);
  std::error_code ec;
  if (!fs::is_regular_file(fs::symlink_status(marker, ec))) return false;
  try {
    const nlohmann::json j = readJsonFile(marker.string());
    return j.is_object() && j.value("format", "") == "occamview-" + kind.kind && j.value("version", 0) >= 1;
  } catch (const Error&) {
    return false;
  } catch (const nlohmann::json::exception&) {
    return false;
  }
}

bool prepareOutputDir(const std::string& dir, const OutputDirKind& kind, bool overwrite, const std::string& flag) {
  std::error_code ec;
  const fs::file_status st = fs::symlink_status(dir, ec);
  if (!fs::exists(st)) return true;
  const fs::file_status target = fs::status(dir, ec);
  if (ec) throw IoError("cannot use " + dir + " as the output directory: " + ec.message() + "; nothing was written");
  if (!fs::is_directory(target)) {
    throw ConfigError(dir + " is not a directory (a file or another thing is there); nothing was written");
  }
  if (fs::is_empty(dir, ec)) return false;
  const bool marked = isOutputDir(dir, kind);
  const std::vector<std::string> others = foreignEntries(dir, kind);
  const bool vowel = std::string("aeiou").find(kind.kind.front()) != std::string::npos;
  const std::string what = (vowel ? "an " : "a ") + kind.kind + " directory of " + kind.command;
  if (!marked) {
    // Recognised by the marker only: a directory of the user's that happens to hold a
    // config.json or an index.html is never taken for an output, with or without overwrite.
    throw ConfigError(dir + " holds files and is not " + what + " (it has no " + outputMarkerName(kind) +
                      "); nothing was written (choose another output path)");
  }
  if (!overwrite) throw ConfigError(dir + " is " + what + " already; " + flag + " replaces it");
  if (!others.empty()) {
    throw ConfigError(dir + " is " + what + ", but holds files that " + kind.command + " does not write: " + listNames(others) +
                      "; " + flag +
                      " removes only its own files, so nothing was removed or written (move them, or choose another "
                      "output path)");
  }
  std::vector<fs::path> ours;  // every entry is the command's own (checked above)
  for (const auto& e : fs::directory_iterator(dir, ec)) ours.push_back(e.path());
  for (const auto& p : ours) {
    fs::remove_all(p, ec);
    if (ec) throw IoError("cannot remove " + p.string() + ": " + ec.message());
  }
  return false;
}

void writeOutputMarker(const std::string& dir, const OutputDirKind& kind) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw IoError("cannot create " + dir + ": " + ec.message());
  const nlohmann::json j = {{"format", "occamview-" + kind.kind}, {"version", kMarkerVersion}, {"revision", gitRevision()}};
  writeFileAtomically((fs::path(dir) / outputMarkerName(kind)).string(), j.dump(1) + "\n");
}

void prepareOutputFile(const std::string& path, bool overwrite, const std::string& flag) {
  std::error_code ec;
  const fs::file_status st = fs::symlink_status(path, ec);
  if (fs::exists(st)) {
    if (!fs::is_regular_file(fs::status(path, ec))) {
      throw ConfigError(path + " exists and is not a regular file; nothing was written");
    }
    if (!overwrite) throw ConfigError(path + " exists; " + flag + " replaces it (nothing was written)");
  }
  const fs::path parent = fs::absolute(path).parent_path();
  fs::create_directories(parent, ec);
  if (ec) throw IoError("cannot create " + parent.string() + ": " + ec.message());
}

const OutputDirKind& runOutputKind() {
  static const OutputDirKind k{
      "run",
      "occamview run",
      {"config.json", "metrics.json", "timings.json", "trajectory.txt", "trajectory.ply", "planning.jsonl",
       "planning_scene.jsonl", "map_f*.ply", "coverage_f*.ply", "occupancy_*.png", "candidates.ply", "targets.ply",
       "objects.json", "proxies.ply", "detector_frames", "replay.json", "boxes_*.png", "detections.jsonl"}};
  return k;
}

const OutputDirKind& renderOutputKind() {
  static const OutputDirKind k{"render",
                               "occamview render",
                               {"rgb.png", "depth.png", "instance.png", "instance_vis.png", "pose.txt", "camera.json", "*/"}};
  return k;
}

const OutputDirKind& detectOutputKind() {
  static const OutputDirKind k{
      "detect", "occamview detect", {"detections.jsonl", "score.json", "memory_score.json", "boxes_*.png", "detector_frames"}};
  return k;
}

const OutputDirKind& reportOutputKind() {
  static const OutputDirKind k{"report", "occamview report", {"index.html", "tables", "figures", "viewer"}};
  return k;
}

const OutputDirKind& viewerOutputKind() {
  static const OutputDirKind k{"viewer", "occamview view", {"index.html", "viewer.js", "data"}};
  return k;
}

const OutputDirKind& evalRenderOutputKind() {
  static const OutputDirKind k{"eval-render", "occamview eval --render-dir", {"view_*.png"}};
  return k;
}

}  // namespace occamview
