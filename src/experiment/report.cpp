#include "occamview/experiment/report.h"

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
#include "occamview/episode/output_dir.h"
#include "occamview/experiment/behaviour_analysis.h"
#include "occamview/experiment/floor_analysis.h"
#include "occamview/experiment/protocol.h"
#include "occamview/experiment/statistics.h"
#include "occamview/experiment/sweep.h"
#include "occamview/experiment/viewer_export.h"
#include "occamview/scene/scene_io.h"
#include "report_data.h"

namespace occamview {

namespace fs = std::filesystem;
using namespace figures;        // NOLINT: the report draws with these helpers throughout
using namespace report_detail;  // NOLINT

// ---------------------------------------------------------------------------------------------

namespace {

// One results directory's protocol as the report's sections read it.
struct SetView {
  const ResultSet& rs;
  std::string set, base;            ///< the protocol's name and its baseline method
  std::vector<int> budgets;         ///< sorted
  std::vector<std::string> others;  ///< every method but the baseline
  bool ablation = false;            ///< the protocol's `kind: ablation` (its default for one budget)
  explicit SetView(const ResultSet& r) : rs(r), set(r.protocol.name), base(r.baseline()), budgets(r.protocol.budgets) {
    std::sort(budgets.begin(), budgets.end());
    for (const auto& m : rs.protocol.methods)
      if (m.name != base) others.push_back(m.name);
    ablation = r.protocol.kind == Protocol::Kind::kAblation;
  }
  /// The budget of the per-object tables and figures: f160, else the last one.
  int objectBudget() const { return std::count(budgets.begin(), budgets.end(), 160) ? 160 : budgets.back(); }
};

void addFigure(ReportSummary& sum, const std::string& name) { sum.figures.push_back("figures/" + name); }

// Main results per budget (Comp., C.R., Acc. with CIs and the change) and per scene at f80/f160.
void mainTables(const SetView& sv, ReportSummary& sum) {
  const ResultSet& rs = sv.rs;
  const std::string &set = sv.set, &base = sv.base;
  const std::vector<int>& budgets = sv.budgets;
  const std::vector<std::string>& others = sv.others;
  Table t{"main_" + set,
          set + ": main results (observable GT; mean ± 95 % CI over scenes, seeds averaged within a scene)",
          {"budget"},
          {}};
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
    Table ps{"perscene_" + set + "_f" + std::to_string(b),
             set + ": per scene at f" + std::to_string(b) + " (seeds averaged)",
             {"scene", "Comp. " + base, "C.R. " + base},
             {}};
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
void statsTable(const SetView& sv, ReportSummary& sum) {
  const ResultSet& rs = sv.rs;
  const std::string &set = sv.set, &base = sv.base;
  const std::vector<int>& budgets = sv.budgets;
  const std::vector<std::string>& others = sv.others;
  std::vector<std::pair<std::string, std::string>> pairs;  // (method, against)
  bool explicit_baselines = false;
  for (const auto& m : others) pairs.push_back({m, base});
  for (const auto& m : rs.protocol.methods) {
    if (m.baseline.empty()) continue;
    explicit_baselines = true;
    if (m.baseline != base) pairs.push_back({m.name, m.baseline});
  }
  std::vector<std::string> header = {
      "method", "budget",           "scenes",          "ΔC.R. (%)",          "95 % CI",        "p", "ΔComp. (cm)", "95 % CI",
      "p",      "ΔObj. Comp. (cm)", "steps / episode", "changed choice (%)", "mean floor size"};
  if (explicit_baselines) header.insert(header.begin() + 1, "against");
  Table st{"stats_" + set,
           set + ": method − " + (explicit_baselines ? std::string("baseline") : base) +
               " (paired over scene means; bootstrap 95 % CI resampling scenes; Wilcoxon signed-rank p; planning "
               "steps, changed choices and floor size over the steps before each budget)",
           header,
           {}};
  for (const auto& [m, against] : pairs) {
    for (int b : budgets) {
      const StepCounts c = countSteps(rs, m, b);
      const auto dcr = pairedDiffs(sceneMeans(rs, m, b, "cr"), sceneMeans(rs, against, b, "cr"));
      const auto dco = pairedDiffs(sceneMeans(rs, m, b, "comp"), sceneMeans(rs, against, b, "comp"));
      const auto dob = pairedDiffs(sceneMeans(rs, m, b, "objcomp"), sceneMeans(rs, against, b, "objcomp"));
      const Interval icr = bootstrapMeanCi(dcr, 10000, 1), ico = bootstrapMeanCi(dco, 10000, 2);
      std::vector<std::string> row = {
          m, "f" + std::to_string(b), std::to_string(dcr.size()), signedF2(mean(dcr)), "[" + f2(icr.lo) + ", " + f2(icr.hi) + "]",
          dcr.empty() ? "n/a" : pText(wilcoxonSignedRankP(dcr)), signedF2(mean(dco)), "[" + f2(ico.lo) + ", " + f2(ico.hi) + "]",
          dco.empty() ? "n/a" : pText(wilcoxonSignedRankP(dco)), signedF2(mean(dob)),
          c.episodes ? f2(double(c.steps) / c.episodes) : "n/a", c.steps ? f2(100.0 * c.changed / c.steps) : "n/a",
          // "-": the selector has no geo-floor (not a missing value)
          c.floor_n ? f2(c.floor_sum / c.floor_n) : "-"};
      if (explicit_baselines) row.insert(row.begin() + 1, against);
      st.rows.push_back(row);
    }
  }
  if (!st.rows.empty()) sum.tables.push_back(st);
}

// The geo-floor per planning step (why it is as small as it is), for the methods that have one.
void floorTables(const SetView& sv, const fs::path& fig_dir, ReportSummary& sum) {
  const ResultSet& rs = sv.rs;
  const std::string& set = sv.set;
  const std::vector<int>& budgets = sv.budgets;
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
void objectClassTable(const SetView& sv, ReportSummary& sum) {
  const ResultSet& rs = sv.rs;
  const std::string &set = sv.set, &base = sv.base;
  const std::vector<std::string>& others = sv.others;
  const int b = sv.objectBudget();
  const std::map<std::string, PointMetrics> none;
  auto classes = [&](const EpisodeRecord& r) -> const std::map<std::string, PointMetrics>& {
    const BudgetRecord* e = r.metrics.at(b);
    return e ? e->metrics.objects_by_class : none;
  };
  Table oc{"objclass_" + set + "_f" + std::to_string(b),
           set + " at f" + std::to_string(b) +
               ": Object Completion per class (observable GT points of the class), each method − " + base +
               ", paired over (scene, seed); 95 % bootstrap CI, Wilcoxon p; classes seen in at least 3 pairs",
           {"method", "class", "pairs", "Obj. Comp. " + base + " (cm)", "Obj. Comp. method (cm)", "Δ (cm)", "95 % CI", "p",
            "ΔC.R. (%)"},
           {}};
  for (const auto& m : others) {
    std::map<std::string, std::vector<std::array<double, 4>>> per;  // class → (comp base, comp m, cr base, cr m)
    forEachPair(rs, base, m, [&](const EpisodeRecord& ra, const EpisodeRecord& rb) {
      const auto &ca = classes(ra), &cb = classes(rb);
      for (const auto& [cls, va] : ca) {
        const auto it = cb.find(cls);
        if (it == cb.end()) continue;
        const PointMetrics& vb = it->second;
        if (std::isnan(va.completion_cm) || std::isnan(vb.completion_cm)) continue;  // null: no point of the class
        per[cls].push_back({va.completion_cm, vb.completion_cm, va.completion_ratio_pct, vb.completion_ratio_pct});
      }
    });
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

// The objects the method's choices were made for (report_objects.cpp).
void creditTables(const SetView& sv, const fs::path& fig_dir, ReportSummary& sum) {
  std::vector<std::string> figs;
  creditedObjectTables(sv.rs, sv.set, sv.base, sv.others, sv.objectBudget(), fig_dir, sum.tables, figs);
  for (const auto& f : figs) addFigure(sum, f);
}

// What the frames went to: planning steps, paths, look-arounds, proxies in view, levels.
void behaviourTables(const SetView& sv, ReportSummary& sum) {
  const ResultSet& rs = sv.rs;
  const std::string& set = sv.set;
  const std::vector<int>& budgets = sv.budgets;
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

// One row per method at the (last) budget: scene C.R., Completion, Accuracy, Object Completion.
void ablationTable(const SetView& sv, ReportSummary& sum) {
  const ResultSet& rs = sv.rs;
  const std::string &set = sv.set, &base = sv.base;
  const std::vector<int>& budgets = sv.budgets;
  const int b = budgets.back();
  Table ab{"ablation_" + set,
           set + " at f" + std::to_string(b) + " (observable GT; mean ± 95 % CI over scenes)",
           {"method", "Comp. (cm)", "C.R. (%)", "Acc. (cm)", "Obj. Comp. (cm)", "ΔC.R. vs " + base, "ΔObj. Comp. vs " + base},
           {}};
  for (const auto& m : rs.protocol.methods) {
    ab.rows.push_back({m.name, meanCi(values(sceneMeans(rs, m.name, b, "comp"))), meanCi(values(sceneMeans(rs, m.name, b, "cr"))),
                       meanCi(values(sceneMeans(rs, m.name, b, "acc"))), meanCi(values(sceneMeans(rs, m.name, b, "objcomp"))),
                       signedF2(mean(pairedDiffs(sceneMeans(rs, m.name, b, "cr"), sceneMeans(rs, base, b, "cr")))),
                       signedF2(mean(pairedDiffs(sceneMeans(rs, m.name, b, "objcomp"), sceneMeans(rs, base, b, "objcomp"))))});
  }
  sum.tables.push_back(ab);
}

// C.R. and Completion over budgets, and the per-scene ΔC.R. bars of every method.
void setFigures(const SetView& sv, const fs::path& fig_dir, ReportSummary& sum) {
  const ResultSet& rs = sv.rs;
  const std::string& set = sv.set;
  const std::vector<int>& budgets = sv.budgets;
  const std::vector<std::string>& others = sv.others;
  if (budgets.size() > 1) {
    lineFigure(fig_dir / (set + "_cr"), rs, "cr", "C.R. obs (%)");
    addFigure(sum, set + "_cr.png");
    lineFigure(fig_dir / (set + "_comp"), rs, "comp", "Completion obs (cm)");
    addFigure(sum, set + "_comp.png");
  }
  for (const auto& m : others) {
    const int b = sv.objectBudget();
    deltaBars(fig_dir / (set + "_delta_cr_" + m + "_f" + std::to_string(b)), rs, m, b, "cr", "ΔC.R. (%)");
    addFigure(sum, set + "_delta_cr_" + m + "_f" + std::to_string(b) + ".png");
  }
}

// Qualitative top-down views (first seed): each method, and the difference to the baseline.
// Longer than 80 lines: one pass over the coverage files of each (scene, budget), drawing each
// figure from the points it has read.
void topDownFigures(const SetView& sv, const fs::path& fig_dir, ReportSummary& sum) {
  const ResultSet& rs = sv.rs;
  const std::string &set = sv.set, &base = sv.base;
  const std::vector<int>& budgets = sv.budgets;
  const std::vector<std::string>& others = sv.others;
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
        topDown(
            fig_dir / (tag + "_" + mname), *which, keep, [&](std::size_t i) { return which->covered[i] ? kCovered : kMissing; },
            sc.name + " f" + std::to_string(b) + " " + mname + " (seed " + std::to_string(seed) + ")",
            {{"covered", kCovered}, {"missing", kMissing}}, 80);
        addFigure(sum, tag + "_" + mname + ".png");
      }
      const std::vector<std::pair<std::string, Rgb>> diff_legend = {
          {"covered by both", kBoth}, {"missing in both", kMissing}, {"only " + other, kOnlyB}, {"only " + base, kOnlyA}};
      auto diffColour = [&](std::size_t i) {
        return A.covered[i] && B.covered[i] ? kBoth : !A.covered[i] && !B.covered[i] ? kMissing : B.covered[i] ? kOnlyB : kOnlyA;
      };
      topDown(fig_dir / (tag + "_diff"), A, keep, diffColour, sc.name + " f" + std::to_string(b) + ": " + other + " vs " + base,
              diff_legend, 80);
      addFigure(sum, tag + "_diff.png");
      // Object level at f160 (or the last budget): the four objects with the most observable points.
      if (b == sv.objectBudget()) {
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
                  scene.objects[static_cast<std::size_t>(id)].class_name + " (" + sc.name + ", f" + std::to_string(b) + ")",
                  diff_legend, 250);
          addFigure(sum, name + ".png");
        }
      }
    }
  }
}

// index.html: every table, every figure, the episode viewers (written here when `viewers`).
std::string indexHtml(const std::vector<std::string>& dirs, const std::vector<ResultSet>& sets, const fs::path& out, bool viewers,
                      ReportSummary& sum) {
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
        html << "<li><a href=\"" << htmlEscape(rel) << "/index.html\">" << htmlEscape(rs.protocol.name + ": " + k.first)
             << ", seed " << k.second << "</a></li>\n";
      }
    }
    html << "</ul>\n";
  } else {
    html << "<p>Not written: <code>occamview report --viewer</code> writes one per scene and seed "
            "(or <code>occamview view RUN_DIR&hellip; -o DIR</code> for chosen episodes).</p>\n";
  }
  html << "</body></html>\n";
  return html.str();
}

}  // namespace

ReportSummary writeReport(const std::vector<std::string>& dirs, const std::string& out_dir, bool allow_incomplete, bool viewers,
                          bool overwrite) {
  std::vector<std::string> skipped;
  ReportSummary sum;
  std::vector<ResultSet> sets;
  for (const auto& d : dirs) sets.push_back(loadResults(d, allow_incomplete, skipped));
  sum.skipped = skipped;
  prepareOutputDir(out_dir, reportOutputKind(), overwrite);  // after the results are read, before a file is written
  writeOutputMarker(out_dir, reportOutputKind());
  const fs::path out(out_dir), tables_dir = out / "tables", fig_dir = out / "figures";
  fs::create_directories(tables_dir);
  fs::create_directories(fig_dir);
  for (const auto& rs : sets) {
    sum.episodes += rs.episodes.size();
    const SetView v(rs);
    if (!v.ablation) mainTables(v, sum);
    statsTable(v, sum);
    floorTables(v, fig_dir, sum);
    objectClassTable(v, sum);
    creditTables(v, fig_dir, sum);
    behaviourTables(v, sum);
    if (v.ablation) ablationTable(v, sum);
    setFigures(v, fig_dir, sum);
    if (!v.others.empty() && !v.ablation) topDownFigures(v, fig_dir, sum);
  }
  for (const auto& t : sum.tables) {
    writeFileAtomically((tables_dir / (t.id + ".md")).string(), t.markdown());
    writeFileAtomically((tables_dir / (t.id + ".csv")).string(), t.csv());
    writeFileAtomically((tables_dir / (t.id + ".tex")).string(), t.latex());
  }
  writeFileAtomically((out / "index.html").string(), indexHtml(dirs, sets, out, viewers, sum));
  return sum;
}

}  // namespace occamview
