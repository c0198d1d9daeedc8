#include "occamview/experiment/floor_analysis.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>

#include "figures.h"
#include "occamview/episode/planning_log.h"
#include "report_data.h"

namespace occamview {

namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr int kRanks[3] = {1, 2, 4};  // 0-based positions of the 2nd, 3rd, 5th best

double median(std::vector<double> v) {
  v.erase(std::remove_if(v.begin(), v.end(), [](double x) { return !std::isfinite(x); }), v.end());
  if (v.empty()) return kNaN;
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}
}  // namespace

std::vector<FloorStep> readFloorSteps(const std::filesystem::path& planning_jsonl, int max_budget) {
  std::vector<FloorStep> out;
  for (const auto& j : readPlanningLog(planning_jsonl.string())) {
    if (!j.contains("selection") || !j["selection"].contains("floor_size") || !j.contains("top_ig_geo")) continue;
    if (j.contains("frame") && !report_detail::stepShapesBudget(j["frame"].get<int>(), max_budget)) continue;
    const auto& top = j["top_ig_geo"];
    if (!top.is_array() || top.empty()) continue;
    FloorStep s;
    s.floor_size = static_cast<int>(j["selection"]["floor_size"].get<double>());
    if (j.contains("chosen") && j["chosen"].contains("reason")) s.reason = j["chosen"]["reason"].get<std::string>();
    const double g0 = top[0].value("ig_geo", 0.0), c0 = top[0].value("ig", 0.0);
    for (int k = 0; k < 3; ++k) {
      const auto r = static_cast<std::size_t>(kRanks[k]);
      const bool has = r < top.size() && g0 > 0 && c0 > 0;
      s.ratio[k] = has ? top[r].value("ig_geo", 0.0) / g0 : kNaN;
      s.count_ratio[k] = has ? top[r].value("ig", 0.0) / c0 : kNaN;
    }
    out.push_back(s);
  }
  return out;
}

FloorSummary summariseFloor(const std::vector<FloorStep>& steps) {
  FloorSummary f;
  f.steps = steps.size();
  std::vector<double> r[3], c[3], share;
  std::size_t ones = 0;
  double sum = 0;
  for (const auto& s : steps) {
    sum += s.floor_size;
    ones += s.floor_size == 1;
    for (int k = 0; k < 3; ++k) {
      r[k].push_back(s.ratio[k]);
      c[k].push_back(s.count_ratio[k]);
    }
    // ratio = count_ratio · distance_ratio, so log ratio splits into the two logs.
    if (std::isfinite(s.ratio[0]) && s.ratio[0] < 1 && s.ratio[0] > 0 && s.count_ratio[0] > 0) {
      share.push_back(std::log(s.ratio[0] / s.count_ratio[0]) / std::log(s.ratio[0]));
    }
  }
  const double n = static_cast<double>(std::max<std::size_t>(steps.size(), 1));
  f.mean_floor = steps.empty() ? kNaN : sum / n;
  f.share_floor_one = steps.empty() ? kNaN : 100.0 * static_cast<double>(ones) / n;
  for (int k = 0; k < 3; ++k) {
    f.median_ratio[k] = median(r[k]);
    f.median_count_ratio[k] = median(c[k]);
  }
  f.median_distance_share = median(share);
  return f;
}

void floorReport(const std::string& set, const std::vector<std::pair<std::string, std::vector<FloorStep>>>& by_method, double tau,
                 const std::filesystem::path& fig_dir, ReportSummary& sum) {
  using figures::f2;
  Table t{
      "floor_" + set,
      set +
          ": the geo-floor per planning step (IG^_geo of the k-th best = IG_geo / best; count = its coverage count / the best's; "
          "distance share = median share of the best–2nd gap made by the (1 − softmax(d)) factor)",
      {"method", "steps", "mean |C_floor|", "|C_floor| = 1 (%)", "IG^ 2nd", "IG^ 3rd", "IG^ 5th", "count 2nd", "count 3rd",
       "count 5th", "distance share"},
      {}};
  for (const auto& entry : by_method) {
    const std::string& m = entry.first;  // not a structured binding: lambdas below capture it
    const std::vector<FloorStep>& steps = entry.second;
    if (steps.empty()) continue;
    const FloorSummary f = summariseFloor(steps);
    t.rows.push_back({m, std::to_string(f.steps), f2(f.mean_floor), f2(f.share_floor_one), f2(f.median_ratio[0]),
                      f2(f.median_ratio[1]), f2(f.median_ratio[2]), f2(f.median_count_ratio[0]), f2(f.median_count_ratio[1]),
                      f2(f.median_count_ratio[2]), f2(f.median_distance_share)});
    // Histogram: share of steps per 0.05 bin of IG^_geo, for the 2nd, 3rd and 5th best.
    constexpr int kBins = 20;
    double hist[3][kBins] = {};
    double counted[3] = {};
    for (const auto& s : steps)
      for (int k = 0; k < 3; ++k) {
        if (!std::isfinite(s.ratio[k])) continue;
        const int b = std::clamp(static_cast<int>(s.ratio[k] * kBins), 0, kBins - 1);
        hist[k][b] += 1;
        counted[k] += 1;
      }
    double ymax = 0.05;
    for (int k = 0; k < 3; ++k)
      for (int b = 0; b < kBins; ++b) {
        if (counted[k] > 0) hist[k][b] /= counted[k];
        ymax = std::max(ymax, hist[k][b]);
      }
    const std::string name = set + "_floor_hist_" + m;
    figures::saveFigure(fig_dir / name, 640, 400, [&](cairo_t* cr, double w, double h) {
      const figures::Axes a{70, 40, w - 20, h - 60, 0, 1, 0, std::ceil(ymax * 10 + 0.2) / 10};
      figures::drawAxes(cr, a, set + " / " + m + ": IG^_geo of the k-th best candidate (" + std::to_string(f.steps) + " steps)",
                        "IG_geo / best IG_geo", "share of steps", {0, 0.2, 0.4, 0.6, 0.8, 1.0}, 1);
      const char* names[3] = {"2nd", "3rd", "5th"};
      for (int k = 0; k < 3; ++k) {
        const auto c = figures::kPalette[k];
        cairo_set_source_rgb(cr, c.r, c.g, c.b);
        cairo_set_line_width(cr, 2);
        for (int b = 0; b < kBins; ++b) {
          const double x0 = a.px(static_cast<double>(b) / kBins), x1 = a.px(static_cast<double>(b + 1) / kBins),
                       y = a.py(hist[k][b]);
          if (b == 0)
            cairo_move_to(cr, x0, y);
          else
            cairo_line_to(cr, x0, y);
          cairo_line_to(cr, x1, y);
        }
        cairo_stroke(cr);
        figures::text(cr, a.x0 + 10, a.y0 + 18 + 16 * k, names[k], 12);
        cairo_rectangle(cr, a.x0 + 40, a.y0 + 9 + 16 * k, 20, 3);
        cairo_fill(cr);
      }
      cairo_set_source_rgb(cr, 0.3, 0.3, 0.3);
      cairo_set_line_width(cr, 1);
      cairo_move_to(cr, a.px(tau), a.y0);
      cairo_line_to(cr, a.px(tau), a.y1);
      cairo_stroke(cr);
      figures::text(cr, a.px(tau) - 30, a.y0 + 14, "τ " + f2(tau), 11);
    });
    sum.figures.push_back("figures/" + name + ".png");
  }
  if (!t.rows.empty()) sum.tables.push_back(t);
}

}  // namespace occamview
