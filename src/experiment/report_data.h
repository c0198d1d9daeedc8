#pragma once
// Inside the report (report.cpp): the episodes of a results directory as read, the per-scene
// statistics every table uses, and the figures. Not an API.

#include <cstdint>
#include <filesystem>
#include <functional>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "figures.h"
#include "occamview/core/pose.h"
#include "occamview/eval/metrics_json.h"
#include "occamview/experiment/protocol.h"
#include "occamview/experiment/report.h"

namespace occamview::report_detail {

namespace fs = std::filesystem;
using figures::Rgb;

// One planning step of an episode, as planning.jsonl logged it.
struct StepRecord {
  int frame = 0;
  bool changed = false;
  double floor_size = std::numeric_limits<double>::quiet_NaN();  // NaN: the selector has no geo-floor
};

struct EpisodeRecord {
  std::string scene, method, dir;
  std::uint64_t seed = 0;
  RunMetrics metrics;
  std::vector<StepRecord> steps;  // the planning steps a run to the protocol's largest budget makes
};

// Whether a planning step at `frame` shapes the frames up to `budget`: a step at frame t plans the
// frames after t, and an episode plans at t only while t + 1 < its last budget.
inline bool stepShapesBudget(int frame, int budget) { return frame + 1 < budget; }

// A method's planning steps that shape the frames up to `budget` (stepShapesBudget), over all its
// episodes.
struct StepCounts {
  int episodes = 0, steps = 0, changed = 0, floor_n = 0;
  double floor_sum = 0;
};

struct ResultSet {
  Protocol protocol;
  std::string dir;
  std::vector<EpisodeRecord> episodes;
  std::string baseline() const { return protocol.baseline; }  ///< the protocol's `baseline:`
};

StepCounts countSteps(const ResultSet& rs, const std::string& method, int budget);

struct LabelledPoints {
  std::vector<Vec3f> p;
  std::vector<std::int32_t> instance;
  std::vector<std::uint8_t> covered, observable;
};

/// s with &, < and > as HTML entities.
std::string htmlEscape(const std::string& s);

ResultSet loadResults(const std::string& dir, bool allow_incomplete, std::vector<std::string>& skipped);

// Metric keys of metrics.json, per budget entry.
double metric(const BudgetRecord& budget_entry, const std::string& key);

const BudgetRecord* budgetEntry(const EpisodeRecord& r, int budget);

// Per scene: the mean over its seeds (seeds are averaged within a scene; scenes are the samples).
std::map<std::string, double> sceneMeans(const ResultSet& rs, const std::string& method, int budget, const std::string& key);

std::vector<double> values(const std::map<std::string, double>& m);

// Each (scene, seed) that has an episode of `base` and of `method`: f(base's, method's), in the
// order of the results.
void forEachPair(const ResultSet& rs, const std::string& base, const std::string& method,
                 const std::function<void(const EpisodeRecord&, const EpisodeRecord&)>& f);

// Paired differences method − baseline over the scenes both have.
std::vector<double> pairedDiffs(const std::map<std::string, double>& a, const std::map<std::string, double>& base);

std::string pText(double p);

std::string signedF2(double v);

std::string meanCi(const std::vector<double>& v);

// Mean over scenes ± t-CI per budget, one line and band per method.
void lineFigure(const fs::path& base, const ResultSet& rs, const std::string& key, const std::string& ylabel);

// Per-scene Δ (method − baseline, seeds averaged) at one budget.
void deltaBars(const fs::path& base, const ResultSet& rs, const std::string& method, int budget, const std::string& key,
               const std::string& label);

LabelledPoints readCoverage(const fs::path& ply);

// Top-down view of the observable GT points (ceilings left out), drawn from low to high.
// colour(i) returns the colour of point i. `keep` selects the points.
void topDown(const fs::path& base, const LabelledPoints& lp, const std::vector<std::uint8_t>& keep,
             const std::function<Rgb(std::size_t)>& colour, const std::string& title,
             const std::vector<std::pair<std::string, Rgb>>& legend, double px_per_m);

// Object Completion of the objects credited at a chosen step (planning.jsonl "credit"), each
// method against `base` at `budget`: a summary (credited, never credited, per class) and a table
// per object (report_objects.cpp), and figures of the objects with the largest differences
// (their file names appended to figure_files).
void creditedObjectTables(const ResultSet& rs, const std::string& set, const std::string& base,
                          const std::vector<std::string>& others, int budget, const fs::path& fig_dir, std::vector<Table>& tables,
                          std::vector<std::string>& figure_files);

inline const Rgb kCovered{0.16, 0.67, 0.24}, kMissing{0.82, 0.16, 0.16}, kBoth{0.62, 0.62, 0.62}, kOnlyB{0.86, 0.0, 0.86},
    kOnlyA{0.12, 0.43, 0.9};

}  // namespace occamview::report_detail
