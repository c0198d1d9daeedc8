#pragma once
// metrics.json, the one schema of evaluation results: its writer and its reader. Each budget entry
// holds where the run stood (frames, path) and the evaluation in groups: observable, all,
// object_observable, object_all, object_observable_by_class, object_observable_by_instance and
// render. `occamview eval` writes the same groups for one map (evaluationJson); docs/episode.md
// describes the run directory.

#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "occamview/eval/evaluator.h"

namespace occamview {

/// One budget of a run: where it stood at the snapshot, and the map's evaluation there.
struct BudgetRecord {
  int budget = 0;
  int frames = 0;  ///< trajectory length at the snapshot (= budget)
  double travelled_m = 0, turned_deg = 0;
  int planning_steps = 0;
  EvalMetrics metrics;
};

/// A run's metrics.json: what ran, whether it reached its last budget, one entry per budget.
struct RunMetrics {
  std::string scene, method;
  std::uint64_t seed = 0;
  bool complete = false;
  std::vector<BudgetRecord> budgets;
  /// The entry of `budget`, or nullptr.
  const BudgetRecord* at(int budget) const;
};

/// The evaluation groups of one map (NaN as null).
nlohmann::json evalMetricsJson(const EvalMetrics& m);
/// The inverse of evalMetricsJson (null, and the accuracy the object groups do not store, as NaN;
/// a group left out reads as empty). FormatError
/// naming `what` and the field on a value of the wrong type.
EvalMetrics evalMetricsFromJson(const nlohmann::json& j, const std::string& what);

/// The metrics.json text of a run.
std::string runMetricsJson(const RunMetrics& run);
/// metrics.json from its JSON value; FormatError naming `what` and the field when it is not one.
RunMetrics runMetricsFromJson(const nlohmann::json& j, const std::string& what);
/// The same from its text.
RunMetrics parseRunMetrics(const std::string& text, const std::string& what);
/// A run directory's metrics.json (read by readJsonFile: IoError when it cannot be read,
/// FormatError when it is not JSON).
RunMetrics readRunMetrics(const std::string& run_dir);

}  // namespace occamview
