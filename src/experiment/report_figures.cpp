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
#include "occamview/core/angles.h"
#include "occamview/core/error.h"
#include "occamview/core/file_io.h"
#include "occamview/core/json_io.h"
#include "occamview/core/ply_io.h"
#include "occamview/experiment/behaviour_analysis.h"
#include "occamview/experiment/floor_analysis.h"
#include "occamview/experiment/protocol.h"
#include "occamview/experiment/statistics.h"
#include "occamview/experiment/sweep.h"
#include "occamview/experiment/viewer_export.h"
#include "occamview/scene/scene_io.h"
#include "report_data.h"

namespace occamview::report_detail {

using namespace figures;  // NOLINT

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
  if (!(ymax > ymin)) {
    ymin = 0;
    ymax = 1;
  }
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
        if (!started)
          cairo_move_to(cr, a.px(budgets[i]), a.py(s.hi[i]));
        else
          cairo_line_to(cr, a.px(budgets[i]), a.py(s.hi[i]));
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
        if (!started)
          cairo_move_to(cr, a.px(budgets[i]), a.py(s.m[i]));
        else
          cairo_line_to(cr, a.px(budgets[i]), a.py(s.m[i]));
        started = true;
      }
      cairo_stroke(cr);
      for (std::size_t i = 0; i < budgets.size(); ++i) {
        if (!std::isfinite(s.m[i])) continue;
        cairo_arc(cr, a.px(budgets[i]), a.py(s.m[i]), 3, 0, 2 * kPi);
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
      if (d[i].second >= 0)
        cairo_set_source_rgb(cr, 0.85, 0.2, 0.55);
      else
        cairo_set_source_rgb(cr, 0.2, 0.4, 0.8);
      cairo_rectangle(cr, xc - bw / 2, std::min(y0, y1), bw, std::abs(y1 - y0));
      cairo_fill(cr);
      cairo_set_source_rgb(cr, 0, 0, 0);
      cairo_save(cr);
      cairo_translate(cr, xc, ax.y1 + 8);
      cairo_rotate(cr, kPi / 5);
      text(cr, 0, 0, d[i].first, 10);
      cairo_restore(cr);
    }
  });
}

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
             const std::function<Rgb(std::size_t)>& colour, const std::string& title,
             const std::vector<std::pair<std::string, Rgb>>& legend, double px_per_m) {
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
  if (idx.empty()) {
    x0 = y0 = 0;
    x1 = y1 = 1;
  }
  std::stable_sort(idx.begin(), idx.end(), [&](std::size_t a, std::size_t b) { return lp.p[a].z() < lp.p[b].z(); });
  const double W = std::max(240.0, (x1 - x0) * px_per_m + 40),
               H = (y1 - y0) * px_per_m + 40 + 22.0 * (1 + static_cast<double>(legend.size()) / 2);
  saveFigure(
      base, W, H,
      [&](cairo_t* cr, double, double) {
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
      },
      false);
}

}  // namespace occamview::report_detail
