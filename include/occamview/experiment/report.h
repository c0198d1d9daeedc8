#pragma once
// `occamview report`: the paper's tables from our runs (Markdown, CSV, LaTeX booktabs), the
// statistics the paper does not give, figures (PNG and SVG through Cairo) and report/index.html.

#include <string>
#include <vector>

namespace occamview {

struct Table {
  std::string id, title;
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;
  std::string markdown() const;
  std::string csv() const;
  std::string latex() const;
  std::string html() const;
};

struct ReportSummary {
  std::vector<Table> tables;
  std::vector<std::string> figures;  ///< paths relative to the report directory
  std::size_t episodes = 0;
  std::vector<std::string> skipped;  ///< with allow_incomplete: finished episodes left out (their pair is not)
  std::vector<std::string> viewers;  ///< with viewers: each (set, scene, seed)'s viewer, relative to the report
};

/// Reads every episode of the results directories (each written by `occamview sweep`) and writes
/// tables/<id>.{md,csv,tex}, figures/*.{png,svg} and index.html into out_dir. An episode of the grid
/// that is missing or unfinished is a NotFoundError listing them; with `allow_incomplete` the
/// (scene, seed) pairs it belongs to are left out for every method (listed in `skipped`).
/// With `viewers`, the episode viewer of every (scene, seed) — its methods side by side — is
/// written to viewer/<set>_<scene>_s<seed>/ and linked from index.html. out_dir must be missing,
/// empty, or a report directory (its occamview-report.json marker) replaced with `overwrite`
/// (prepareOutputDir: never a directory holding other files).
ReportSummary writeReport(const std::vector<std::string>& results_dirs, const std::string& out_dir, bool allow_incomplete = false,
                          bool viewers = false, bool overwrite = false);

}  // namespace occamview
