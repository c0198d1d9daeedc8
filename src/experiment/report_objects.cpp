// The report's object-level claim: Object Completion of the objects a method's choices were made
// for. An object counts as credited in an episode when its proxy voxels held part of the AC (eq. 9)
// of a view the agent went to (planning.jsonl's "credit", scene instances from the memory); it is
// compared with the same object in the baseline's episode of the same scene and seed.

#include <algorithm>
#include <cmath>
#include <map>
#include <set>

#include "occamview/core/json_io.h"
#include "occamview/core/pose.h"
#include "occamview/episode/planning_log.h"
#include "occamview/experiment/statistics.h"
#include "report_data.h"

namespace occamview::report_detail {

namespace {

// Per scene instance: the planned steps whose chosen view credited it.
std::map<std::int32_t, int> creditedInstances(const EpisodeRecord& r) {
  std::map<std::int32_t, int> steps;
  const fs::path log = fs::path(r.dir) / "planning.jsonl";
  for (const auto& line : readPlanningLog(log.string())) {
    if (!line.contains("credit")) continue;
    std::set<std::int32_t> here;
    for (const auto& c : line.at("credit"))
      for (const auto& id : c.value("instances", nlohmann::json::array())) here.insert(id.get<std::int32_t>());
    for (std::int32_t id : here) ++steps[id];
  }
  return steps;
}

// One credited object in one (scene, seed): its Object Completion in both episodes.
struct ObjectPair {
  std::string scene, class_name;
  std::int32_t instance = 0;
  std::uint64_t seed = 0;
  int steps = 0;                        ///< planned steps that credited it (method's episode)
  double base_cm = 0, method_cm = 0;    ///< Obj. Comp.
  double base_pct = 0, method_pct = 0;  ///< C.R. of its points
  const EpisodeRecord *base = nullptr, *method = nullptr;
};

struct Split {
  std::vector<ObjectPair> credited, uncredited;
};

Split objectPairs(const ResultSet& rs, const std::string& base, const std::string& method, int budget) {
  Split out;
  forEachPair(rs, base, method, [&](const EpisodeRecord& ra, const EpisodeRecord& rb) {
    const BudgetRecord *ea = ra.metrics.at(budget), *eb = rb.metrics.at(budget);
    if (!ea || !eb) return;
    const std::map<std::int32_t, int> credited = creditedInstances(rb);
    for (const auto& [id, mb] : eb->metrics.objects_by_instance) {
      const auto it = ea->metrics.objects_by_instance.find(id);
      if (it == ea->metrics.objects_by_instance.end()) continue;
      const PointMetrics &a = it->second.points, &b = mb.points;
      if (std::isnan(a.completion_cm) || std::isnan(b.completion_cm)) continue;
      const auto c = credited.find(id);
      ObjectPair p{rb.scene,
                   mb.class_name,
                   id,
                   rb.seed,
                   c == credited.end() ? 0 : c->second,
                   a.completion_cm,
                   b.completion_cm,
                   a.completion_ratio_pct,
                   b.completion_ratio_pct,
                   &ra,
                   &rb};
      (p.steps > 0 ? out.credited : out.uncredited).push_back(p);
    }
  });
  return out;
}

std::vector<std::string> deltaCells(const std::vector<ObjectPair>& v) {
  std::vector<double> a, b, d, dcr;
  for (const auto& p : v) {
    a.push_back(p.base_cm);
    b.push_back(p.method_cm);
    d.push_back(p.method_cm - p.base_cm);
    dcr.push_back(p.method_pct - p.base_pct);
  }
  const Interval ci = bootstrapMeanCi(d);
  return {std::to_string(v.size()),
          figures::f2(mean(a)),
          figures::f2(mean(b)),
          signedF2(mean(d)),
          "[" + figures::f2(ci.lo) + ", " + figures::f2(ci.hi) + "]",
          pText(wilcoxonSignedRankP(d)),
          signedF2(mean(dcr))};
}

// Orthographic views of one object's observable GT points, coloured by coverage: top (x–y),
// front (x–z) and side (y–z), one row per episode.
void objectFigure(const fs::path& file, const ObjectPair& p, const std::string& base, const std::string& method, int budget) {
  const std::string ply = "coverage_f" + std::to_string(budget) + ".ply";
  if (!fs::exists(fs::path(p.base->dir) / ply) || !fs::exists(fs::path(p.method->dir) / ply)) return;  // save_labels off
  const LabelledPoints A = readCoverage(fs::path(p.base->dir) / ply), B = readCoverage(fs::path(p.method->dir) / ply);
  if (A.p.size() != B.p.size()) return;
  std::vector<std::size_t> idx;
  for (std::size_t i = 0; i < A.p.size(); ++i)
    if (A.observable[i] && A.instance[i] == p.instance) idx.push_back(i);
  if (idx.empty()) return;
  Vec3f lo = A.p[idx[0]], hi = lo;
  for (std::size_t i : idx) {
    lo = lo.cwiseMin(A.p[i]);
    hi = hi.cwiseMax(A.p[i]);
  }
  const double panel = 180, gap = 16, top = 44, left = 110;
  const float span = std::max(0.05f, (hi - lo).maxCoeff());
  const double scale = (panel - 10) / span;
  const int axes[3][2] = {{0, 1}, {0, 2}, {1, 2}};
  const char* names[3] = {"top (x-y)", "front (x-z)", "side (y-z)"};
  const double W = left + 3 * (panel + gap), H = top + 2 * (panel + gap) + 30;
  figures::saveFigure(
      file, W, H,
      [&](cairo_t* cr, double, double) {
        cairo_set_source_rgb(cr, 1, 1, 1);
        cairo_paint(cr);
        cairo_set_source_rgb(cr, 0, 0, 0);
        figures::text(cr, 10, 18,
                      p.scene + " / " + p.class_name + " #" + std::to_string(p.instance) + ", seed " + std::to_string(p.seed) +
                          ", f" + std::to_string(budget) + ": Obj. Comp. " + figures::f2(p.base_cm) + " → " +
                          figures::f2(p.method_cm) + " cm",
                      12);
        for (int v = 0; v < 3; ++v) figures::text(cr, left + v * (panel + gap) + panel / 2, top - 6, names[v], 11, true);
        for (int row = 0; row < 2; ++row) {
          const LabelledPoints& L = row == 0 ? A : B;
          const double y0 = top + row * (panel + gap);
          cairo_set_source_rgb(cr, 0, 0, 0);
          figures::text(cr, 10, y0 + panel / 2, row == 0 ? base : method, 11);
          const double pct = row == 0 ? p.base_pct : p.method_pct;
          figures::text(cr, 10, y0 + panel / 2 + 16, "C.R. " + figures::f2(pct) + " %", 10);
          for (int v = 0; v < 3; ++v) {
            const double x0 = left + v * (panel + gap);
            cairo_set_source_rgb(cr, 0.94, 0.94, 0.94);
            cairo_rectangle(cr, x0, y0, panel, panel);
            cairo_fill(cr);
            const int a = axes[v][0], b = axes[v][1];
            // Far points first: those nearer the viewer (higher in the third axis) are drawn last.
            const int c = 3 - a - b;
            std::vector<std::size_t> order = idx;
            std::stable_sort(order.begin(), order.end(), [&](std::size_t i, std::size_t j) {
              return v == 1 ? L.p[i][c] > L.p[j][c] : L.p[i][c] < L.p[j][c];
            });
            for (std::size_t i : order) {
              const Rgb col = L.covered[i] ? kCovered : kMissing;
              cairo_set_source_rgb(cr, col.r, col.g, col.b);
              const double px = x0 + 5 + (L.p[i][a] - lo[a]) * scale, py = y0 + panel - 5 - (L.p[i][b] - lo[b]) * scale;
              cairo_rectangle(cr, px - 1, py - 1, 2, 2);
              cairo_fill(cr);
            }
          }
        }
        const double ly = top + 2 * (panel + gap) + 6;
        for (int k = 0; k < 2; ++k) {
          const Rgb col = k == 0 ? kCovered : kMissing;
          cairo_set_source_rgb(cr, col.r, col.g, col.b);
          cairo_rectangle(cr, left + 150.0 * k, ly, 12, 12);
          cairo_fill(cr);
          cairo_set_source_rgb(cr, 0, 0, 0);
          figures::text(cr, left + 150.0 * k + 16, ly + 10, k == 0 ? "covered (< threshold)" : "missing", 11);
        }
      },
      false);
}

}  // namespace

void creditedObjectTables(const ResultSet& rs, const std::string& set, const std::string& base,
                          const std::vector<std::string>& others, int budget, const fs::path& fig_dir, std::vector<Table>& tables,
                          std::vector<std::string>& figure_files) {
  const std::string fb = "_f" + std::to_string(budget);
  Table per_object{"objcredit_" + set + fb,
                   set + " at f" + std::to_string(budget) +
                       ": Object Completion of each object credited at a chosen step (its proxies held part of the "
                       "chosen view's AC), method − " +
                       base +
                       ", paired over the seeds where it was credited; 95 % "
                       "bootstrap CI, Wilcoxon p; best first",
                   {"method", "scene", "object", "class", "seeds", "steps credited", "Obj. Comp. " + base + " (cm)",
                    "Obj. Comp. method (cm)", "Δ (cm)", "95 % CI", "p", "ΔC.R. (%)"},
                   {}};
  Table summary{"objcredit_summary_" + set + fb,
                set + " at f" + std::to_string(budget) + ": Object Completion, method − " + base +
                    ", over (scene, seed, object) pairs: the objects credited at a chosen step, those never credited, "
                    "and the credited ones per class (classes with at least 3 pairs)",
                {"method", "objects", "pairs", "Obj. Comp. " + base + " (cm)", "Obj. Comp. method (cm)", "Δ (cm)", "95 % CI", "p",
                 "ΔC.R. (%)"},
                {}};
  for (const auto& m : others) {
    const Split s = objectPairs(rs, base, m, budget);
    if (s.credited.empty()) continue;
    auto row = [&](const std::string& what, const std::vector<ObjectPair>& v) {
      std::vector<std::string> r = {m, what};
      for (auto& c : deltaCells(v)) r.push_back(c);
      summary.rows.push_back(r);
    };
    row("credited", s.credited);
    if (!s.uncredited.empty()) row("never credited", s.uncredited);
    std::map<std::string, std::vector<ObjectPair>> by_class;
    for (const auto& p : s.credited) by_class[p.class_name].push_back(p);
    std::vector<std::pair<std::string, std::vector<ObjectPair>>> classes(by_class.begin(), by_class.end());
    std::stable_sort(classes.begin(), classes.end(),
                     [](const auto& a, const auto& b) { return a.second.size() > b.second.size(); });
    for (const auto& [cls, v] : classes)
      if (v.size() >= 3) row("credited: " + cls, v);

    std::map<std::pair<std::string, std::int32_t>, std::vector<ObjectPair>> by_object;
    for (const auto& p : s.credited) by_object[{p.scene, p.instance}].push_back(p);
    std::vector<std::pair<double, const std::vector<ObjectPair>*>> order;
    for (const auto& [key, v] : by_object) {
      double d = 0;
      for (const auto& p : v) d += p.method_cm - p.base_cm;
      order.emplace_back(d / static_cast<double>(v.size()), &v);
    }
    std::stable_sort(order.begin(), order.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
    for (const auto& [d, v] : order) {
      int steps = 0;
      for (const auto& p : *v) steps += p.steps;
      const std::vector<std::string> cells = deltaCells(*v);
      per_object.rows.push_back({m, v->front().scene, std::to_string(v->front().instance), v->front().class_name, cells[0],
                                 std::to_string(steps), cells[1], cells[2], cells[3], cells[4], cells[5], cells[6]});
    }
    // The objects with the largest gain and the largest loss, each at its seed of largest |Δ|.
    std::vector<const std::vector<ObjectPair>*> shown;
    for (std::size_t k = 0; k < order.size() && k < 3; ++k) shown.push_back(order[k].second);
    if (order.size() > 3 && order.back().first > 0) shown.push_back(order.back().second);
    for (std::size_t k = 0; k < shown.size(); ++k) {
      const ObjectPair* best = &shown[k]->front();
      for (const auto& p : *shown[k])
        if (std::abs(p.method_cm - p.base_cm) > std::abs(best->method_cm - best->base_cm)) best = &p;
      const std::string name = "objcredit_" + set + fb + "_" + m + "_" + std::to_string(k);
      objectFigure(fig_dir / name, *best, base, m, budget);
      if (fs::exists(fig_dir / (name + ".png"))) figure_files.push_back(name + ".png");
    }
  }
  if (!summary.rows.empty()) tables.push_back(summary);
  if (!per_object.rows.empty()) tables.push_back(per_object);
}

}  // namespace occamview::report_detail
