#include "occamview/experiment/report.h"
#include "occamview/experiment/viewer_export.h"

#include <cairo.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <set>
#include <sstream>

#include <nlohmann/json.hpp>

#include "occamview/core/error.h"
#include "occamview/core/json_io.h"
#include "occamview/core/file_io.h"
#include "occamview/core/ply_io.h"
#include "occamview/experiment/protocol.h"
#include "occamview/experiment/statistics.h"
#include "occamview/experiment/sweep.h"
#include "occamview/scene/scene_io.h"
#include "figures.h"
#include "occamview/experiment/behaviour_analysis.h"
#include "occamview/experiment/floor_analysis.h"

namespace occamview {

namespace fs = std::filesystem;
using namespace figures;  // NOLINT: the report draws with these helpers throughout

// ---------------------------------------------------------------------------------------------
// Tables

namespace {

std::string csvField(const std::string& s) {
  if (s.find_first_of(",\"\n") == std::string::npos) return s;
  std::string q = "\"";
  for (char c : s) q += c == '"' ? std::string("\"\"") : std::string(1, c);
  return q + "\"";
}

std::string latexEscape(const std::string& s) {
  std::string o;
  for (char c : s) {
    if (c == '%' || c == '&' || c == '_' || c == '#' || c == '$') o += '\\';
    o += c;
  }
  // ± and Δ for LaTeX
  std::string r;
  for (std::size_t i = 0; i < o.size(); ++i) {
    if (o.compare(i, 2, "±") == 0) { r += "$\\pm$"; i += 1; }
    else if (o.compare(i, 2, "Δ") == 0) { r += "$\\Delta$"; i += 1; }
    else r += o[i];
  }
  return r;
}

std::string htmlEscape(const std::string& s) {
  std::string o;
  for (char c : s) {
    if (c == '<') o += "&lt;";
    else if (c == '>') o += "&gt;";
    else if (c == '&') o += "&amp;";
    else o += c;
  }
  return o;
}

}  // namespace

std::string Table::markdown() const {
  std::ostringstream o;
  o << "**" << title << "**\n\n|";
  for (const auto& h : header) o << " " << h << " |";
  o << "\n|";
  for (std::size_t i = 0; i < header.size(); ++i) o << (i == 0 ? "---|" : "---:|");
  o << "\n";
  for (const auto& r : rows) {
    o << "|";
    for (const auto& c : r) o << " " << c << " |";
    o << "\n";
  }
  return o.str();
}

std::string Table::csv() const {
  std::ostringstream o;
  for (std::size_t i = 0; i < header.size(); ++i) o << (i ? "," : "") << csvField(header[i]);
  o << "\n";
  for (const auto& r : rows) {
    for (std::size_t i = 0; i < r.size(); ++i) o << (i ? "," : "") << csvField(r[i]);
    o << "\n";
  }
  return o.str();
}

std::string Table::latex() const {
  std::ostringstream o;
  o << "% " << title << "\n\\begin{tabular}{l" << std::string(header.size() - 1, 'r') << "}\n\\toprule\n";
  for (std::size_t i = 0; i < header.size(); ++i) o << (i ? " & " : "") << latexEscape(header[i]);
  o << " \\\\\n\\midrule\n";
  for (const auto& r : rows) {
    for (std::size_t i = 0; i < r.size(); ++i) o << (i ? " & " : "") << latexEscape(r[i]);
    o << " \\\\\n";
  }
  o << "\\bottomrule\n\\end{tabular}\n";
  return o.str();
}

std::string Table::html() const {
  std::ostringstream o;
  o << "<h3 id=\"" << id << "\">" << htmlEscape(title) << "</h3>\n<p><a href=\"tables/" << id << ".md\">md</a> · <a href=\"tables/"
    << id << ".csv\">csv</a> · <a href=\"tables/" << id << ".tex\">tex</a></p>\n<table>\n<tr>";
  for (const auto& h : header) o << "<th>" << htmlEscape(h) << "</th>";
  o << "</tr>\n";
  for (const auto& r : rows) {
    o << "<tr>";
    for (const auto& c : r) o << "<td>" << htmlEscape(c) << "</td>";
    o << "</tr>\n";
  }
  o << "</table>\n";
  return o.str();
}

// ---------------------------------------------------------------------------------------------
// Results

namespace {

struct EpisodeRecord {
  std::string scene, method, dir;
  std::uint64_t seed = 0;
  nlohmann::json metrics;
  int steps = 0, changed = 0, floor_n = 0;
  double floor_sum = 0;
};

struct ResultSet {
  Protocol protocol;
  std::string dir;
  std::vector<EpisodeRecord> episodes;
  std::string baseline() const {
    for (const auto& m : protocol.methods)
      if (m.name == "geometric") return m.name;
    return protocol.methods.front().name;
  }
};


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
    missing.push_back(ed.string() + (fs::exists(ed / "metrics.json") ? " (metrics.json incomplete or unreadable)" : " (no metrics.json)"));
  }
  if (!missing.empty() && !allow_incomplete) {
    std::string list;
    for (std::size_t i = 0; i < missing.size() && i < 10; ++i) list += "\n  " + missing[i];
    if (missing.size() > 10) list += "\n  … and " + std::to_string(missing.size() - 10) + " more";
    throw NotFoundError("report: " + std::to_string(missing.size()) + " episodes of " + dir +
                        " are not finished (run the sweep to the end, or pass --allow-incomplete to report the complete "
                        "(scene, seed) pairs only):" + list);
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
    r.metrics = readJsonFile((ed / "metrics.json").string());
    std::ifstream log(ed / "planning.jsonl");
    for (std::string line; std::getline(log, line);) {
      const auto j = nlohmann::json::parse(line, nullptr, false);
      if (j.is_discarded() || !j.contains("changed_choice")) continue;
      // Only the steps a run to this protocol's largest budget makes (the episode plans at frame t
      // only while t + 1 < its last budget): an episode reused from a longer sweep (--reuse) counts
      // what the run it stands in for would have counted.
      if (j.contains("frame") && j["frame"].get<int>() + 1 >= max_budget) continue;
      ++r.steps;
      r.changed += j["changed_choice"].get<bool>();
      if (j.contains("selection") && j["selection"].contains("floor_size")) {
        r.floor_sum += j["selection"]["floor_size"].get<double>();
        ++r.floor_n;
      }
    }
    rs.episodes.push_back(std::move(r));
  }
  return rs;
}

// Metric keys of metrics.json, per budget entry.
double metric(const nlohmann::json& budget_entry, const std::string& key) {
  auto num = [](const nlohmann::json& v) { return v.is_number() ? v.get<double>() : std::nan(""); };
  if (key == "comp") return num(budget_entry["observable"]["completion_cm"]);
  if (key == "cr") return num(budget_entry["observable"]["completion_ratio_pct"]);
  if (key == "acc") return num(budget_entry["observable"]["accuracy_cm"]);
  if (key == "objcomp") return num(budget_entry["object_observable"]["completion_cm"]);
  if (key == "comp_all") return num(budget_entry["all"]["completion_cm"]);
  if (key == "cr_all") return num(budget_entry["all"]["completion_ratio_pct"]);
  if (key == "acc_all") return num(budget_entry["all"]["accuracy_cm"]);
  throw ConfigError("report: unknown metric " + key);
}

const nlohmann::json* budgetEntry(const EpisodeRecord& r, int budget) {
  for (const auto& b : r.metrics["budgets"])
    if (b["budget"].get<int>() == budget) return &b;
  return nullptr;
}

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

// ---------------------------------------------------------------------------------------------
// Figures (Cairo: every figure drawn once as PNG and once as SVG by the same code)

// Mean over scenes ± t-CI per budget, one line and band per method.
void lineFigure(const fs::path& base, const ResultSet& rs, const std::string& key, const std::string& ylabel) {
  std::vector<int> budgets = rs.protocol.budgets;
  std::sort(budgets.begin(), budgets.end());
  struct Series {
    std::string name;
    std::vector<double> m, lo, hi;
  };
  std::vector<Series> series;
  double ymin = 1e300, ymax = -1e300;
  for (const auto& meth : rs.protocol.methods) {
    Series s{meth.name, {}, {}, {}};
    for (int b : budgets) {
      const auto v = values(sceneMeans(rs, meth.name, b, key));
      const double m = mean(v), h = ci95HalfWidth(v);
      s.m.push_back(m);
      s.lo.push_back(m - h);
      s.hi.push_back(m + h);
      if (std::isfinite(m)) {
        ymin = std::min(ymin, m - h);
        ymax = std::max(ymax, m + h);
      }
    }
    series.push_back(s);
  }
  if (!(ymax > ymin)) { ymin = 0; ymax = 1; }
  const double pad = 0.05 * (ymax - ymin);
  const double W = 640, H = 420;
  saveFigure(base, W, H, [&](cairo_t* cr, double, double) {
    const double xmin = budgets.front(), xmax = budgets.size() > 1 ? budgets.back() : budgets.front() + 1;
    Axes a{70, 40, W - 170, H - 60, xmin, xmax, ymin - pad, ymax + pad};
    drawAxes(cr, a, rs.protocol.name + ": " + ylabel + " (mean over scenes, 95 % CI)", "frame budget", ylabel,
             std::vector<double>(budgets.begin(), budgets.end()));
    for (std::size_t k = 0; k < series.size(); ++k) {
      const Rgb c = kPalette[k % 6];
      const auto& s = series[k];
      cairo_set_source_rgba(cr, c.r, c.g, c.b, 0.18);
      bool started = false;
      for (std::size_t i = 0; i < budgets.size(); ++i) {
        if (!std::isfinite(s.hi[i])) continue;
        if (!started) cairo_move_to(cr, a.px(budgets[i]), a.py(s.hi[i])); else cairo_line_to(cr, a.px(budgets[i]), a.py(s.hi[i]));
        started = true;
      }
      for (std::size_t i = budgets.size(); i-- > 0;)
        if (std::isfinite(s.lo[i])) cairo_line_to(cr, a.px(budgets[i]), a.py(s.lo[i]));
      cairo_close_path(cr);
      cairo_fill(cr);
      cairo_set_source_rgb(cr, c.r, c.g, c.b);
      cairo_set_line_width(cr, 2);
      started = false;
      for (std::size_t i = 0; i < budgets.size(); ++i) {
        if (!std::isfinite(s.m[i])) continue;
        if (!started) cairo_move_to(cr, a.px(budgets[i]), a.py(s.m[i])); else cairo_line_to(cr, a.px(budgets[i]), a.py(s.m[i]));
        started = true;
      }
      cairo_stroke(cr);
      for (std::size_t i = 0; i < budgets.size(); ++i) {
        if (!std::isfinite(s.m[i])) continue;
        cairo_arc(cr, a.px(budgets[i]), a.py(s.m[i]), 3, 0, 2 * M_PI);
        cairo_fill(cr);
      }
      cairo_rectangle(cr, W - 160, 50 + 20.0 * static_cast<double>(k), 14, 10);
      cairo_fill(cr);
      cairo_set_source_rgb(cr, 0, 0, 0);
      text(cr, W - 140, 59 + 20.0 * static_cast<double>(k), s.name, 11);
    }
  });
}

// Per-scene Δ (method − baseline, seeds averaged) at one budget.
void deltaBars(const fs::path& base, const ResultSet& rs, const std::string& method, int budget, const std::string& key,
               const std::string& label) {
  const auto a = sceneMeans(rs, method, budget, key), g = sceneMeans(rs, rs.baseline(), budget, key);
  std::vector<std::pair<std::string, double>> d;
  for (const auto& [s, v] : a)
    if (g.count(s)) d.emplace_back(s, v - g.at(s));
  double lim = 0.5;
  for (const auto& [s, v] : d) lim = std::max(lim, std::abs(v));
  const double W = std::max(420.0, 90.0 * static_cast<double>(d.size()) + 120), H = 380;
  saveFigure(base, W, H, [&](cairo_t* cr, double, double) {
    Axes ax{70, 40, W - 20, H - 90, 0, std::max<double>(1, static_cast<double>(d.size())), -lim * 1.1, lim * 1.1};
    drawAxes(cr, ax, rs.protocol.name + ": " + label + ", " + method + " − " + rs.baseline() + " at f" + std::to_string(budget),
             "", label, {});
    cairo_set_source_rgb(cr, 0, 0, 0);
    cairo_move_to(cr, ax.x0, ax.py(0));
    cairo_line_to(cr, ax.x1, ax.py(0));
    cairo_stroke(cr);
    for (std::size_t i = 0; i < d.size(); ++i) {
      const double xc = ax.px(static_cast<double>(i) + 0.5), bw = 0.6 * (ax.x1 - ax.x0) / static_cast<double>(d.size());
      const double y0 = ax.py(0), y1 = ax.py(d[i].second);
      if (d[i].second >= 0) cairo_set_source_rgb(cr, 0.85, 0.2, 0.55); else cairo_set_source_rgb(cr, 0.2, 0.4, 0.8);
      cairo_rectangle(cr, xc - bw / 2, std::min(y0, y1), bw, std::abs(y1 - y0));
      cairo_fill(cr);
      cairo_set_source_rgb(cr, 0, 0, 0);
      cairo_save(cr);
      cairo_translate(cr, xc, ax.y1 + 8);
      cairo_rotate(cr, M_PI / 5);
      text(cr, 0, 0, d[i].first, 10);
      cairo_restore(cr);
    }
  });
}

struct LabelledPoints {
  std::vector<Vec3f> p;
  std::vector<std::int32_t> instance;
  std::vector<std::uint8_t> covered, observable;
};

LabelledPoints readCoverage(const fs::path& ply) {
  const PlyData d = readPly(ply.string());
  const PlyElement& v = d.require("vertex", ply.string());
  LabelledPoints lp;
  const auto& x = v.require("x", ply.string()).values;
  const auto& y = v.require("y", ply.string()).values;
  const auto& z = v.require("z", ply.string()).values;
  const auto& inst = v.require("instance", ply.string()).values;
  const auto& cov = v.require("covered", ply.string()).values;
  const auto& obs = v.require("observable", ply.string()).values;
  for (std::size_t i = 0; i < v.count; ++i) {
    lp.p.emplace_back(static_cast<float>(x[i]), static_cast<float>(y[i]), static_cast<float>(z[i]));
    lp.instance.push_back(static_cast<std::int32_t>(inst[i]));
    lp.covered.push_back(cov[i] != 0);
    lp.observable.push_back(obs[i] != 0);
  }
  return lp;
}

// Top-down view of the observable GT points (ceilings left out), drawn from low to high.
// colour(i) returns the colour of point i. `keep` selects the points.
void topDown(const fs::path& base, const LabelledPoints& lp, const std::vector<std::uint8_t>& keep,
             const std::function<Rgb(std::size_t)>& colour, const std::string& title, const std::vector<std::pair<std::string, Rgb>>& legend,
             double px_per_m) {
  float x0 = 1e9f, x1 = -1e9f, y0 = 1e9f, y1 = -1e9f;
  std::vector<std::size_t> idx;
  for (std::size_t i = 0; i < lp.p.size(); ++i) {
    if (!keep[i]) continue;
    idx.push_back(i);
    x0 = std::min(x0, lp.p[i].x());
    x1 = std::max(x1, lp.p[i].x());
    y0 = std::min(y0, lp.p[i].y());
    y1 = std::max(y1, lp.p[i].y());
  }
  if (idx.empty()) { x0 = y0 = 0; x1 = y1 = 1; }
  std::stable_sort(idx.begin(), idx.end(), [&](std::size_t a, std::size_t b) { return lp.p[a].z() < lp.p[b].z(); });
  const double W = std::max(240.0, (x1 - x0) * px_per_m + 40), H = (y1 - y0) * px_per_m + 40 + 22.0 * (1 + static_cast<double>(legend.size()) / 2);
  saveFigure(base, W, H, [&](cairo_t* cr, double, double) {
    cairo_set_source_rgb(cr, 1, 1, 1);
    cairo_paint(cr);
    for (std::size_t i : idx) {
      const Rgb c = colour(i);
      cairo_set_source_rgb(cr, c.r, c.g, c.b);
      cairo_rectangle(cr, 20 + (lp.p[i].x() - x0) * px_per_m - 1, 30 + (y1 - lp.p[i].y()) * px_per_m - 1, 2, 2);
      cairo_fill(cr);
    }
    cairo_set_source_rgb(cr, 0, 0, 0);
    text(cr, 20, 18, title, 12);
    const double ly = 40 + (y1 - y0) * px_per_m;
    for (std::size_t k = 0; k < legend.size(); ++k) {
      const double lx = 20 + 150.0 * static_cast<double>(k % 2), yy = ly + 20.0 * static_cast<double>(k / 2);
      cairo_set_source_rgb(cr, legend[k].second.r, legend[k].second.g, legend[k].second.b);
      cairo_rectangle(cr, lx, yy, 12, 12);
      cairo_fill(cr);
      cairo_set_source_rgb(cr, 0, 0, 0);
      text(cr, lx + 16, yy + 10, legend[k].first, 11);
    }
  }, false);
}

const Rgb kCovered{0.16, 0.67, 0.24}, kMissing{0.82, 0.16, 0.16}, kBoth{0.62, 0.62, 0.62}, kOnlyB{0.86, 0.0, 0.86},
    kOnlyA{0.12, 0.43, 0.9};

}  // namespace

// ---------------------------------------------------------------------------------------------

ReportSummary writeReport(const std::vector<std::string>& dirs, const std::string& out_dir, bool allow_incomplete,
                          bool viewers) {
  std::vector<std::string> skipped;
  ReportSummary sum;
  std::vector<ResultSet> sets;
  for (const auto& d : dirs) sets.push_back(loadResults(d, allow_incomplete, skipped));
  sum.skipped = skipped;
  const fs::path out(out_dir), tables_dir = out / "tables", fig_dir = out / "figures";
  fs::create_directories(tables_dir);
  fs::create_directories(fig_dir);
  auto addFigure = [&](const std::string& name) { sum.figures.push_back("figures/" + name); };

  for (const auto& rs : sets) {
    sum.episodes += rs.episodes.size();
    const std::string set = rs.protocol.name, base = rs.baseline();
    std::vector<int> budgets = rs.protocol.budgets;
    std::sort(budgets.begin(), budgets.end());
    std::vector<std::string> others;
    for (const auto& m : rs.protocol.methods)
      if (m.name != base) others.push_back(m.name);
    const bool ablation = budgets.size() == 1 || set.rfind("ablation", 0) == 0;

    if (!ablation) {
      // Main results per budget: Comp., C.R., Acc. (mean ± 95 % CI over scenes) and the change.
      Table t{"main_" + set, set + ": main results (observable GT; mean ± 95 % CI over scenes, seeds averaged within a scene)", {"budget"}, {}};
      for (const auto& m : rs.protocol.methods)
        for (const char* k : {"Comp. (cm)", "C.R. (%)", "Acc. (cm)"}) t.header.push_back(std::string(k) + " " + m.name);
      for (const auto& m : others)
        for (const char* k : {"ΔComp.", "ΔC.R.", "ΔAcc."}) t.header.push_back(std::string(k) + " " + m);
      for (int b : budgets) {
        std::vector<std::string> row = {"f" + std::to_string(b)};
        for (const auto& m : rs.protocol.methods)
          for (const char* k : {"comp", "cr", "acc"}) row.push_back(meanCi(values(sceneMeans(rs, m.name, b, k))));
        for (const auto& m : others)
          for (const char* k : {"comp", "cr", "acc"})
            row.push_back(signedF2(mean(pairedDiffs(sceneMeans(rs, m, b, k), sceneMeans(rs, base, b, k)))));
        t.rows.push_back(row);
      }
      sum.tables.push_back(t);
      // Per scene at f80 and f160 (or the budgets there are).
      for (int b : {80, 160}) {
        if (!std::count(budgets.begin(), budgets.end(), b)) continue;
        Table ps{"perscene_" + set + "_f" + std::to_string(b), set + ": per scene at f" + std::to_string(b) + " (seeds averaged)", {"scene", "Comp. " + base, "C.R. " + base}, {}};
        for (const auto& m : others)
          for (const char* k : {"Comp. ", "C.R. ", "ΔComp. ", "ΔC.R. "}) ps.header.push_back(k + m);
        const auto gc = sceneMeans(rs, base, b, "comp"), gr = sceneMeans(rs, base, b, "cr");
        for (const auto& sc : rs.protocol.scenes) {
          if (!gc.count(sc.name)) continue;
          std::vector<std::string> row = {sc.name, f2(gc.at(sc.name)), f2(gr.at(sc.name))};
          for (const auto& m : others) {
            const auto mc = sceneMeans(rs, m, b, "comp"), mr = sceneMeans(rs, m, b, "cr");
            const bool has = mc.count(sc.name) && mr.count(sc.name);
            row.push_back(has ? f2(mc.at(sc.name)) : "n/a");
            row.push_back(has ? f2(mr.at(sc.name)) : "n/a");
            row.push_back(has ? signedF2(mc.at(sc.name) - gc.at(sc.name)) : "n/a");
            row.push_back(has ? signedF2(mr.at(sc.name) - gr.at(sc.name)) : "n/a");
          }
          ps.rows.push_back(row);
        }
        sum.tables.push_back(ps);
      }
    }
    // Statistics: paired differences over scenes, bootstrap CI resampling scenes, Wilcoxon p. Every
    // method against the protocol's baseline, and against its own `baseline` where it names one
    // (then a column says which; without any, the table keeps its plain layout).
    {
      std::vector<std::pair<std::string, std::string>> pairs;  // (method, against)
      bool explicit_baselines = false;
      for (const auto& m : others) pairs.push_back({m, base});
      for (const auto& m : rs.protocol.methods) {
        if (m.baseline.empty()) continue;
        explicit_baselines = true;
        if (m.baseline != base) pairs.push_back({m.name, m.baseline});
      }
      std::vector<std::string> header = {"method", "budget", "scenes", "ΔC.R. (%)", "95 % CI", "p", "ΔComp. (cm)", "95 % CI", "p",
                                         "ΔObj. Comp. (cm)", "changed choice (%)", "mean floor size"};
      if (explicit_baselines) header.insert(header.begin() + 1, "against");
      Table st{"stats_" + set,
               set + ": method − " + (explicit_baselines ? std::string("baseline") : base) +
                   " (paired over scene means; bootstrap 95 % CI resampling scenes; Wilcoxon signed-rank p)",
               header, {}};
      for (const auto& [m, against] : pairs) {
        int steps = 0, changed = 0, fn = 0;
        double fs_ = 0;
        for (const auto& r : rs.episodes) {
          if (r.method != m) continue;
          steps += r.steps;
          changed += r.changed;
          fs_ += r.floor_sum;
          fn += r.floor_n;
        }
        for (int b : budgets) {
          const auto dcr = pairedDiffs(sceneMeans(rs, m, b, "cr"), sceneMeans(rs, against, b, "cr"));
          const auto dco = pairedDiffs(sceneMeans(rs, m, b, "comp"), sceneMeans(rs, against, b, "comp"));
          const auto dob = pairedDiffs(sceneMeans(rs, m, b, "objcomp"), sceneMeans(rs, against, b, "objcomp"));
          const Interval icr = bootstrapMeanCi(dcr, 10000, 1), ico = bootstrapMeanCi(dco, 10000, 2);
          std::vector<std::string> row = {m, "f" + std::to_string(b), std::to_string(dcr.size()), signedF2(mean(dcr)),
                                          "[" + f2(icr.lo) + ", " + f2(icr.hi) + "]", dcr.empty() ? "n/a" : pText(wilcoxonSignedRankP(dcr)),
                                          signedF2(mean(dco)), "[" + f2(ico.lo) + ", " + f2(ico.hi) + "]",
                                          dco.empty() ? "n/a" : pText(wilcoxonSignedRankP(dco)), signedF2(mean(dob)),
                                          steps ? f2(100.0 * changed / steps) : "n/a",
                                          // "-": the selector has no geo-floor (not a missing value)
                                          fn ? f2(fs_ / fn) : "-"};
          if (explicit_baselines) row.insert(row.begin() + 1, against);
          st.rows.push_back(row);
        }
      }
      if (!st.rows.empty()) sum.tables.push_back(st);
    }
    // The geo-floor per planning step (why it is as small as it is), for the methods that have one.
    {
      std::vector<std::pair<std::string, std::vector<FloorStep>>> by_method;
      double tau = 0.85;
      for (const auto& m : rs.protocol.methods) {
        std::vector<FloorStep> steps;
        for (const auto& r : rs.episodes) {
          if (r.method != m.name) continue;
          const auto more = readFloorSteps(fs::path(r.dir) / "planning.jsonl", budgets.back());
          if (!more.empty() && steps.empty()) {
            const auto cfg = readJsonFile((fs::path(r.dir) / "config.json").string());
            tau = cfg["config"]["occamview"].value("tau", tau);
          }
          steps.insert(steps.end(), more.begin(), more.end());
        }
        if (!steps.empty()) by_method.emplace_back(m.name, std::move(steps));
      }
      floorReport(set, by_method, tau, fig_dir, sum);
    }
    // Object Completion per class (the paper's object-level claim): each method against the
    // baseline, paired over (scene, seed) where both runs observed the class, at f160 (or the last
    // budget). Completion is lower-is-better; the C.R. columns are the class's completion ratio.
    {
      const int b = std::count(budgets.begin(), budgets.end(), 160) ? 160 : budgets.back();
      auto classes = [&](const EpisodeRecord& r) -> nlohmann::json {
        for (const auto& e : r.metrics["budgets"])
          if (e.value("budget", -1) == b && e.contains("object_observable_by_class")) return e["object_observable_by_class"];
        return nlohmann::json::object();
      };
      Table oc{"objclass_" + set + "_f" + std::to_string(b),
               set + " at f" + std::to_string(b) + ": Object Completion per class (observable GT points of the class), each method − " +
                   base + ", paired over (scene, seed); 95 % bootstrap CI, Wilcoxon p; classes seen in at least 3 pairs",
               {"method", "class", "pairs", "Obj. Comp. " + base + " (cm)", "Obj. Comp. method (cm)", "Δ (cm)", "95 % CI", "p",
                "ΔC.R. (%)"},
               {}};
      for (const auto& m : others) {
        std::map<std::string, std::vector<std::array<double, 4>>> per;  // class → (comp base, comp m, cr base, cr m)
        for (const auto& ra : rs.episodes) {
          if (ra.method != base) continue;
          for (const auto& rb : rs.episodes) {
            if (rb.method != m || rb.scene != ra.scene || rb.seed != ra.seed) continue;
            const nlohmann::json ca = classes(ra), cb = classes(rb);
            for (const auto& [cls, va] : ca.items()) {
              if (!cb.contains(cls)) continue;
              const auto& vb = cb[cls];
              if (!va["completion_cm"].is_number() || !vb["completion_cm"].is_number()) continue;
              per[cls].push_back({va["completion_cm"].get<double>(), vb["completion_cm"].get<double>(),
                                  va.value("completion_ratio_pct", 0.0), vb.value("completion_ratio_pct", 0.0)});
            }
          }
        }
        std::vector<std::pair<std::string, std::vector<std::array<double, 4>>>> rows(per.begin(), per.end());
        std::stable_sort(rows.begin(), rows.end(), [](const auto& x, const auto& y) { return x.second.size() > y.second.size(); });
        for (const auto& [cls, v] : rows) {
          if (v.size() < 3) continue;
          std::vector<double> ba, bm, d, dcr;
          for (const auto& x : v) {
            ba.push_back(x[0]);
            bm.push_back(x[1]);
            d.push_back(x[1] - x[0]);
            dcr.push_back(x[3] - x[2]);
          }
          const Interval ci = bootstrapMeanCi(d);
          oc.rows.push_back({m, cls, std::to_string(v.size()), f2(mean(ba)), f2(mean(bm)), signedF2(mean(d)),
                             "[" + f2(ci.lo) + ", " + f2(ci.hi) + "]", pText(wilcoxonSignedRankP(d)), signedF2(mean(dcr))});
        }
      }
      if (!oc.rows.empty()) sum.tables.push_back(oc);
    }
    // What the frames went to: planning steps, paths, look-arounds, proxies in view, levels.
    {
      std::vector<BehaviourInput> in;
      for (const auto& sc : rs.protocol.scenes)
        for (const auto& m : rs.protocol.methods)
          for (const auto& r : rs.episodes) {
            if (r.scene != sc.name || r.method != m.name) continue;
            const auto cfg = readJsonFile((fs::path(r.dir) / "config.json").string());
            fs::path sd = cfg["scene"].value("dir", std::string());
            if (!fs::exists(sd / "scene.json")) sd = fs::path(rs.dir) / "scenes" / r.scene;
            in.push_back({r.scene, r.method, r.dir, sd});
          }
      behaviourReport(set, in, budgets.back(), sum);
    }
    if (ablation) {
      // One row per method at the (last) budget: scene C.R., Completion, Accuracy, Object Completion.
      const int b = budgets.back();
      Table ab{"ablation_" + set, set + " at f" + std::to_string(b) + " (observable GT; mean ± 95 % CI over scenes)",
               {"method", "Comp. (cm)", "C.R. (%)", "Acc. (cm)", "Obj. Comp. (cm)", "ΔC.R. vs " + base, "ΔObj. Comp. vs " + base}, {}};
      for (const auto& m : rs.protocol.methods) {
        ab.rows.push_back({m.name, meanCi(values(sceneMeans(rs, m.name, b, "comp"))), meanCi(values(sceneMeans(rs, m.name, b, "cr"))),
                           meanCi(values(sceneMeans(rs, m.name, b, "acc"))), meanCi(values(sceneMeans(rs, m.name, b, "objcomp"))),
                           signedF2(mean(pairedDiffs(sceneMeans(rs, m.name, b, "cr"), sceneMeans(rs, base, b, "cr")))),
                           signedF2(mean(pairedDiffs(sceneMeans(rs, m.name, b, "objcomp"), sceneMeans(rs, base, b, "objcomp"))))});
      }
      sum.tables.push_back(ab);
    }

    // Figures.
    if (budgets.size() > 1) {
      lineFigure(fig_dir / (set + "_cr"), rs, "cr", "C.R. obs (%)");
      addFigure(set + "_cr.png");
      lineFigure(fig_dir / (set + "_comp"), rs, "comp", "Completion obs (cm)");
      addFigure(set + "_comp.png");
    }
    for (const auto& m : others) {
      const int b = std::count(budgets.begin(), budgets.end(), 160) ? 160 : budgets.back();
      deltaBars(fig_dir / (set + "_delta_cr_" + m + "_f" + std::to_string(b)), rs, m, b, "cr", "ΔC.R. (%)");
      addFigure(set + "_delta_cr_" + m + "_f" + std::to_string(b) + ".png");
    }
    // Qualitative top-down views (first seed): each method, and the difference to the baseline.
    if (!others.empty() && !ablation) {
      const std::string other = others.front();
      const std::uint64_t seed = rs.protocol.seeds.front();
      for (const auto& sc : rs.protocol.scenes) {
        const EpisodeRecord *ra = nullptr, *rb = nullptr;
        for (const auto& r : rs.episodes) {
          if (r.scene != sc.name || r.seed != seed) continue;
          if (r.method == base) ra = &r;
          if (r.method == other) rb = &r;
        }
        if (!ra || !rb) continue;
        const auto cfg = readJsonFile((fs::path(ra->dir) / "config.json").string());
        const Scene scene = readSceneDir(cfg["scene"]["dir"].get<std::string>());
        for (int b : budgets) {
          const fs::path pa = fs::path(ra->dir) / ("coverage_f" + std::to_string(b) + ".ply"),
                         pb = fs::path(rb->dir) / ("coverage_f" + std::to_string(b) + ".ply");
          if (!fs::exists(pa) || !fs::exists(pb)) continue;
          const LabelledPoints A = readCoverage(pa), B = readCoverage(pb);
          if (A.p.size() != B.p.size()) continue;
          std::vector<std::uint8_t> keep(A.p.size());
          for (std::size_t i = 0; i < keep.size(); ++i) {
            const auto id = static_cast<std::size_t>(A.instance[i]);
            keep[i] = A.observable[i] && !(id < scene.objects.size() && scene.objects[id].class_name == "ceiling");
          }
          const std::string tag = set + "_" + sc.name + "_f" + std::to_string(b);
          for (const auto* which : {&A, &B}) {
            const std::string mname = which == &A ? base : other;
            topDown(fig_dir / (tag + "_" + mname), *which, keep, [&](std::size_t i) { return which->covered[i] ? kCovered : kMissing; },
                    sc.name + " f" + std::to_string(b) + " " + mname + " (seed " + std::to_string(seed) + ")",
                    {{"covered", kCovered}, {"missing", kMissing}}, 80);
            addFigure(tag + "_" + mname + ".png");
          }
          const std::vector<std::pair<std::string, Rgb>> diff_legend = {
              {"covered by both", kBoth}, {"missing in both", kMissing}, {"only " + other, kOnlyB}, {"only " + base, kOnlyA}};
          auto diffColour = [&](std::size_t i) {
            return A.covered[i] && B.covered[i] ? kBoth : !A.covered[i] && !B.covered[i] ? kMissing : B.covered[i] ? kOnlyB : kOnlyA;
          };
          topDown(fig_dir / (tag + "_diff"), A, keep, diffColour, sc.name + " f" + std::to_string(b) + ": " + other + " vs " + base, diff_legend, 80);
          addFigure(tag + "_diff.png");
          // Object level at f160 (or the last budget): the four objects with the most observable points.
          if (b == (std::count(budgets.begin(), budgets.end(), 160) ? 160 : budgets.back())) {
            std::map<std::int32_t, int> count;
            for (std::size_t i = 0; i < A.p.size(); ++i) {
              const auto id = static_cast<std::size_t>(A.instance[i]);
              if (A.observable[i] && id < scene.objects.size() && !scene.objects[id].structural) ++count[A.instance[i]];
            }
            std::vector<std::pair<int, std::int32_t>> order;
            for (const auto& [id, n] : count) order.emplace_back(-n, id);
            std::sort(order.begin(), order.end());
            for (std::size_t k = 0; k < order.size() && k < 4; ++k) {
              const std::int32_t id = order[k].second;
              std::vector<std::uint8_t> kobj(A.p.size());
              for (std::size_t i = 0; i < kobj.size(); ++i) kobj[i] = A.observable[i] && A.instance[i] == id;
              const std::string name = tag + "_object" + std::to_string(k);
              topDown(fig_dir / name, A, kobj, diffColour,
                      scene.objects[static_cast<std::size_t>(id)].class_name + " (" + sc.name + ", f" + std::to_string(b) + ")", diff_legend, 250);
              addFigure(name + ".png");
            }
          }
        }
      }
    }
  }

  for (const auto& t : sum.tables) {
    writeFileAtomically((tables_dir / (t.id + ".md")).string(), t.markdown());
    writeFileAtomically((tables_dir / (t.id + ".csv")).string(), t.csv());
    writeFileAtomically((tables_dir / (t.id + ".tex")).string(), t.latex());
  }
  std::ostringstream html;
  html << "<!doctype html>\n<html><head><meta charset=\"utf-8\"><title>OccamView report</title>\n"
          "<style>body{font-family:sans-serif;margin:2em;max-width:1400px}table{border-collapse:collapse;margin-bottom:1em}"
          "td,th{border:1px solid #bbb;padding:3px 8px;text-align:right}td:first-child,th:first-child{text-align:left}"
          "img{max-width:640px;margin:4px;border:1px solid #ddd}</style></head><body>\n<h1>OccamView report</h1>\n<p>"
       << sum.episodes << " finished episodes from:";
  for (const auto& d : dirs) html << " <code>" << htmlEscape(d) << "</code>";
  html << ". Metrics over observable GT points; scenes are the samples (seeds averaged within a scene).</p>\n<h2>Tables</h2>\n";
  for (const auto& t : sum.tables) html << t.html();
  html << "<h2>Figures</h2>\n";
  for (const auto& f : sum.figures) {
    const std::string svg = f.substr(0, f.size() - 4) + ".svg";
    const bool has_svg = fs::exists(out / svg);
    html << "<a href=\"" << (has_svg ? svg : f) << "\"><img src=\"" << f << "\" alt=\"" << htmlEscape(f) << "\"></a>\n";
  }
  // Episode viewers: the methods of one (scene, seed) side by side, the baseline first.
  html << "<h2>Episode viewers</h2>\n";
  if (viewers) {
    html << "<ul>\n";
    for (const auto& rs : sets) {
      std::map<std::pair<std::string, std::uint64_t>, std::vector<const EpisodeRecord*>> groups;
      for (const auto& e : rs.episodes) groups[{e.scene, e.seed}].push_back(&e);
      for (auto& [k, eps] : groups) {
        std::stable_sort(eps.begin(), eps.end(), [&](const EpisodeRecord* a, const EpisodeRecord* b) {
          return (a->method == rs.baseline()) > (b->method == rs.baseline());
        });
        std::vector<std::string> run_dirs;
        for (const auto* e : eps) run_dirs.push_back(e->dir);
        const std::string rel = "viewer/" + rs.protocol.name + "_" + k.first + "_s" + std::to_string(k.second);
        writeViewer(run_dirs, (out / rel).string());
        sum.viewers.push_back(rel + "/index.html");
        html << "<li><a href=\"" << htmlEscape(rel) << "/index.html\">" << htmlEscape(rs.protocol.name + ": " + k.first) << ", seed "
             << k.second << "</a></li>\n";
      }
    }
    html << "</ul>\n";
  } else {
    html << "<p>Not written: <code>occamview report --viewer</code> writes one per scene and seed "
            "(or <code>occamview view RUN_DIR&hellip; -o DIR</code> for chosen episodes).</p>\n";
  }
  html << "</body></html>\n";
  writeFileAtomically((out / "index.html").string(), html.str());
  return sum;
}

}  // namespace occamview
