#include "report_data.h"

#include <cairo.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "figures.h"
#include "occamview/core/error.h"
#include "occamview/core/file_io.h"
#include "occamview/core/json_io.h"
#include "occamview/core/ply_io.h"
#include "occamview/episode/planning_log.h"
#include "occamview/experiment/behaviour_analysis.h"
#include "occamview/experiment/floor_analysis.h"
#include "occamview/experiment/protocol.h"
#include "occamview/experiment/statistics.h"
#include "occamview/experiment/sweep.h"
#include "occamview/experiment/viewer_export.h"
#include "occamview/scene/scene_io.h"

namespace occamview::report_detail {

using namespace figures;  // NOLINT

// ---------------------------------------------------------------------------------------------
// Results

ResultSet loadResults(const std::string& dir, bool allow_incomplete, std::vector<std::string>& skipped) {
  ResultSet rs;
  rs.dir = dir;
  std::string proto;
  if (!fs::is_directory(dir)) throw NotFoundError("report: results directory " + dir + " does not exist");
  for (const auto& e : fs::directory_iterator(dir)) {
    const auto n = e.path().filename().string();
    if (n.rfind("protocol_", 0) == 0 && e.path().extension() == ".yaml") proto = e.path().string();
  }
  if (proto.empty()) throw NotFoundError("report: " + dir + " has no protocol_*.yaml (was it written by occamview sweep?)");
  rs.protocol = loadProtocol(proto);
  const int max_budget = *std::max_element(rs.protocol.budgets.begin(), rs.protocol.budgets.end());
  // Methods are compared on paired (scene, seed) runs: a missing or unfinished episode is an error,
  // or, when allowed, drops its (scene, seed) pair for every method.
  std::set<std::pair<std::size_t, std::uint64_t>> incomplete;
  std::vector<std::string> missing;
  for (const auto& e : expandGrid(rs.protocol)) {
    const fs::path ed = fs::path(dir) / e.relativeDir(rs.protocol);
    if (episodeComplete(ed.string())) continue;
    incomplete.insert({e.scene, e.seed});
    missing.push_back(ed.string() +
                      (fs::exists(ed / "metrics.json") ? " (metrics.json incomplete or unreadable)" : " (no metrics.json)"));
  }
  if (!missing.empty() && !allow_incomplete) {
    std::string list;
    for (std::size_t i = 0; i < missing.size() && i < 10; ++i) list += "\n  " + missing[i];
    if (missing.size() > 10) list += "\n  … and " + std::to_string(missing.size() - 10) + " more";
    throw NotFoundError("report: " + std::to_string(missing.size()) + " episodes of " + dir +
                        " are not finished (run the sweep to the end, or pass --allow-incomplete to report the complete "
                        "(scene, seed) pairs only):" +
                        list);
  }
  for (const auto& e : expandGrid(rs.protocol)) {
    const fs::path ed = fs::path(dir) / e.relativeDir(rs.protocol);
    if (incomplete.count({e.scene, e.seed})) {
      if (episodeComplete(ed.string())) skipped.push_back(ed.string() + " (its pair is incomplete)");
      continue;
    }
    EpisodeRecord r;
    r.scene = rs.protocol.scenes[e.scene].name;
    r.method = rs.protocol.methods[e.method].name;
    r.seed = e.seed;
    r.dir = ed.string();
    r.metrics = readRunMetrics(ed.string());
    for (const auto& j : readPlanningLog((ed / "planning.jsonl").string())) {
      if (!j.contains("changed_choice")) continue;
      // Only the steps a run to this protocol's largest budget makes: an episode reused from a
      // longer sweep (--reuse) counts what the run it stands in for would have counted.
      StepRecord step;
      step.frame = j.value("frame", 0);
      if (!stepShapesBudget(step.frame, max_budget)) continue;
      step.changed = j["changed_choice"].get<bool>();
      if (j.contains("selection") && j["selection"].contains("floor_size"))
        step.floor_size = j["selection"]["floor_size"].get<double>();
      r.steps.push_back(step);
    }
    rs.episodes.push_back(std::move(r));
  }
  return rs;
}

StepCounts countSteps(const ResultSet& rs, const std::string& method, int budget) {
  StepCounts c;
  for (const auto& r : rs.episodes) {
    if (r.method != method) continue;
    ++c.episodes;
    for (const auto& step : r.steps) {
      if (!stepShapesBudget(step.frame, budget)) continue;
      ++c.steps;
      c.changed += step.changed;
      if (std::isnan(step.floor_size)) continue;
      c.floor_sum += step.floor_size;
      ++c.floor_n;
    }
  }
  return c;
}

// Metric keys of metrics.json, per budget entry.
double metric(const BudgetRecord& budget_entry, const std::string& key) {
  const EvalMetrics& m = budget_entry.metrics;
  if (key == "comp") return m.observable.completion_cm;
  if (key == "cr") return m.observable.completion_ratio_pct;
  if (key == "acc") return m.observable.accuracy_cm;
  if (key == "objcomp") return m.objects_observable.completion_cm;
  if (key == "comp_all") return m.all.completion_cm;
  if (key == "cr_all") return m.all.completion_ratio_pct;
  if (key == "acc_all") return m.all.accuracy_cm;
  throw ConfigError("report: unknown metric " + key);
}

const BudgetRecord* budgetEntry(const EpisodeRecord& r, int budget) { return r.metrics.at(budget); }

// Per scene: the mean over its seeds (seeds are averaged within a scene; scenes are the samples).
std::map<std::string, double> sceneMeans(const ResultSet& rs, const std::string& method, int budget, const std::string& key) {
  std::map<std::string, std::pair<double, int>> acc;
  for (const auto& r : rs.episodes) {
    if (r.method != method) continue;
    const auto* b = budgetEntry(r, budget);
    if (!b) continue;
    const double v = metric(*b, key);
    if (!std::isfinite(v)) continue;
    acc[r.scene].first += v;
    acc[r.scene].second += 1;
  }
  std::map<std::string, double> out;
  for (const auto& [s, p] : acc) out[s] = p.first / p.second;
  return out;
}

std::vector<double> values(const std::map<std::string, double>& m) {
  std::vector<double> v;
  for (const auto& [k, x] : m) v.push_back(x);
  return v;
}

void forEachPair(const ResultSet& rs, const std::string& base, const std::string& method,
                 const std::function<void(const EpisodeRecord&, const EpisodeRecord&)>& f) {
  for (const auto& ra : rs.episodes) {
    if (ra.method != base) continue;
    for (const auto& rb : rs.episodes)
      if (rb.method == method && rb.scene == ra.scene && rb.seed == ra.seed) f(ra, rb);
  }
}

// Paired differences method − baseline over the scenes both have.
std::vector<double> pairedDiffs(const std::map<std::string, double>& a, const std::map<std::string, double>& base) {
  std::vector<double> d;
  for (const auto& [s, v] : a) {
    const auto it = base.find(s);
    if (it != base.end()) d.push_back(v - it->second);
  }
  return d;
}

std::string pText(double p) {
  if (!std::isfinite(p)) return "n/a";
  if (p < 0.001) return "<0.001";
  std::ostringstream o;
  o.setf(std::ios::fixed);
  o.precision(3);
  o << p;
  return o.str();
}

std::string signedF2(double v) { return std::isfinite(v) && v > 0 ? "+" + f2(v) : f2(v); }

std::string meanCi(const std::vector<double>& v) {
  if (v.empty()) return "n/a";
  return f2(mean(v)) + " ± " + f2(ci95HalfWidth(v));
}

}  // namespace occamview::report_detail
