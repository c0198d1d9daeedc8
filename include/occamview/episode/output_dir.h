#pragma once
// Output directories and files of the CLI's commands (docs/cli.md, "Output directories and files"): the
// one rule that keeps every command from deleting or overwriting what the user did not ask to
// replace. A directory is this program's by a marker file only this program writes
// (`occamview-<kind>.json`: its format, version and revision), never by the names of the files in
// it; `--overwrite` removes only the entries its command writes, and refuses (listing them) when
// anything else is there.

#include <string>
#include <vector>

namespace occamview {

/// What one command writes into its output directory.
struct OutputDirKind {
  std::string kind;     ///< the marker's kind: "run", "render", "detect", "report", "eval-render"
  std::string command;  ///< the command that writes it, for messages ("occamview run")
  /// The top-level entries the command writes: names, or patterns where '*' matches any run of
  /// characters. The marker and the temporary names of interrupted atomic writes are always owned.
  std::vector<std::string> owned;
};

/// The marker's file name, `occamview-<kind>.json`.
std::string outputMarkerName(const OutputDirKind& kind);

/// Whether `dir` holds `kind`'s marker with a format this program wrote.
bool isOutputDir(const std::string& dir, const OutputDirKind& kind);

/// Makes `dir` ready for `kind`'s output before anything is written, and writes nothing itself:
///  - a missing path or an empty directory is fine;
///  - a directory with the marker is refused unless `overwrite`; then its owned entries are
///    removed, but only when nothing else is in it: any other entry (the user's notes, photos,
///    sources) is listed in the ConfigError and nothing is removed;
///  - a directory without the marker is refused, whatever its files are called;
///  - a file, a FIFO or anything else at `dir` is refused.
/// Returns whether `dir` did not exist. `flag` is how the caller spells overwrite in messages.
bool prepareOutputDir(const std::string& dir, const OutputDirKind& kind, bool overwrite, const std::string& flag = "--overwrite");

/// The entries of the directory `dir` that `kind`'s command does not write (sorted; a '/' after
/// a directory's name), for commands that replace their directory whole (the viewer).
std::vector<std::string> foreignEntries(const std::string& dir, const OutputDirKind& kind);

/// "a, b, c and 4 more": at most ten names of a list, for messages.
std::string listNames(const std::vector<std::string>& names);

/// Creates `dir` (and its parents) and writes `kind`'s marker into it, atomically.
void writeOutputMarker(const std::string& dir, const OutputDirKind& kind);

/// Makes `path` ready for a file the command writes: refused when something exists there (a file
/// unless `overwrite`, anything that is not a regular file always); its parent directories are
/// created. ConfigError / IoError naming the path.
void prepareOutputFile(const std::string& path, bool overwrite, const std::string& flag = "--overwrite");

/// The kinds of the CLI's commands.
const OutputDirKind& runOutputKind();
const OutputDirKind& renderOutputKind();
const OutputDirKind& detectOutputKind();
const OutputDirKind& reportOutputKind();
const OutputDirKind& evalRenderOutputKind();
const OutputDirKind& viewerOutputKind();

}  // namespace occamview
