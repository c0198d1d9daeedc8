#include "occamview/experiment/step_figure.h"

#include <algorithm>
#include <cmath>

#include "figures.h"
#include "occamview/core/error.h"
#include "occamview/core/pose.h"

namespace occamview {
namespace {

using figures::Rgb;
using nlohmann::json;

// What the figure shows of one planning step, read from its planning_scene.jsonl line.
struct StepView {
  int nx = 0, ny = 0;
  double vs = 0, ox = 0, oy = 0, oz = 0;
  std::vector<std::uint8_t> layer;  // occupancy states of the slice, row-major (x fastest)
  const json* cands = nullptr;
  std::size_t chosen = 0, geo = 0;
  std::vector<bool> floor;
  double ig_lo = 1e300, ig_hi = -1e300;
  std::vector<std::vector<std::pair<long, long>>> columns;  // proxy voxels seen from above, per proxy
};

StepView readStep(const json& st) {
  StepView v;
  const auto& g = st.at("grid");
  v.nx = g.at("dims")[0].get<int>(), v.ny = g.at("dims")[1].get<int>();
  v.vs = g.at("voxel_size").get<double>();
  v.ox = g.at("origin")[0].get<double>(), v.oy = g.at("origin")[1].get<double>(), v.oz = g.at("origin")[2].get<double>();
  v.layer.assign(static_cast<std::size_t>(v.nx) * v.ny, 0);
  std::size_t at = 0;
  if (st.contains("slice"))
    for (const auto& r : st["slice"].at("states_rle")) {
      const int state = r[0].get<int>();
      const std::size_t n = r[1].get<std::size_t>();
      for (std::size_t k = 0; k < n && at < v.layer.size(); ++k) v.layer[at++] = static_cast<std::uint8_t>(state);
    }
  v.cands = &st.at("candidates");
  v.chosen = st.at("chosen").get<std::size_t>(), v.geo = st.at("geometric_choice").get<std::size_t>();
  v.floor.assign(v.cands->size(), false);
  for (const auto& f : st.at("floor")) v.floor.at(f.get<std::size_t>()) = true;
  for (const auto& c : *v.cands) {
    v.ig_lo = std::min(v.ig_lo, c.at("ig_geo").get<double>());
    v.ig_hi = std::max(v.ig_hi, c.at("ig_geo").get<double>());
  }
  // The (x, y) columns of each proxy's voxels, once each.
  for (const auto& p : st.at("proxies")) {
    std::vector<std::pair<long, long>> cols;
    for (const auto& l : p.at("voxels")) {
      const long i = l.get<long>();
      cols.emplace_back(i % v.nx, (i / v.nx) % v.ny);
    }
    std::sort(cols.begin(), cols.end());
    cols.erase(std::unique(cols.begin(), cols.end()), cols.end());
    v.columns.push_back(std::move(cols));
  }
  return v;
}

// World (x, y) → picture: world x right, world y up, `scale` pixels per metre, 20 px left margin
// and 70 px of title above.
struct Frame2d {
  double bx0 = 1e300, by0 = 1e300, bx1 = -1e300, by1 = -1e300;
  double scale = 1;
  void grow(double x, double y) {
    bx0 = std::min(bx0, x), by0 = std::min(by0, y), bx1 = std::max(bx1, x), by1 = std::max(by1, y);
  }
  double px(double x) const { return 20 + (x - bx0) * scale; }
  double py(double y) const { return 70 + (by1 - y) * scale; }
};

// The picture covers what is known of the layer, the candidates and the boxes, 0.3 m around.
Frame2d frameOf(const StepView& v, const json& st, const std::string& what) {
  Frame2d fr;
  for (int y = 0; y < v.ny; ++y)
    for (int x = 0; x < v.nx; ++x)
      if (v.layer[static_cast<std::size_t>(y) * v.nx + x] != 0) fr.grow(v.ox + (x + 0.5) * v.vs, v.oy + (y + 0.5) * v.vs);
  for (const auto& c : *v.cands) {
    const Pose T = parsePoseTum(c.at("pose_tum").get<std::string>(), what + ": pose_tum");
    fr.grow(T.translation().x(), T.translation().y());
  }
  for (const auto& b : st.at("objects")) {
    fr.grow(b.at("extent_min")[0].get<double>(), b.at("extent_min")[1].get<double>());
    fr.grow(b.at("extent_max")[0].get<double>(), b.at("extent_max")[1].get<double>());
  }
  fr.bx0 -= 0.3, fr.by0 -= 0.3, fr.bx1 += 0.3, fr.by1 += 0.3;
  fr.scale = std::clamp(800.0 / std::max(fr.bx1 - fr.bx0, fr.by1 - fr.by0), 20.0, 400.0);
  return fr;
}

Rgb hue(std::size_t k) {  // distinct colours per object (golden-angle hues)
  const double h = std::fmod(k * 0.618034, 1.0) * 6.0;
  const double f = h - std::floor(h), q = 1 - f;
  const Rgb table[6] = {{1, f, 0}, {q, 1, 0}, {0, 1, f}, {0, q, 1}, {f, 0, 1}, {1, 0, q}};
  const Rgb c = table[static_cast<int>(h) % 6];
  return Rgb{0.15 + 0.7 * c.r, 0.15 + 0.7 * c.g, 0.15 + 0.7 * c.b};
}

// The occupancy slice, then the proxy columns tinted by their object.
void drawLayerAndProxies(cairo_t* cr, const Frame2d& fr, const StepView& v, const json& st) {
  const Rgb colours[4] = {{0.62, 0.62, 0.62}, {0.97, 0.97, 0.95}, {0.86, 0.92, 0.98}, {0.45, 0.12, 0.12}};
  const double vs = v.vs, scale = fr.scale;
  for (int y = 0; y < v.ny; ++y)
    for (int x = 0; x < v.nx; ++x) {
      const Rgb c = colours[std::min<int>(v.layer[static_cast<std::size_t>(y) * v.nx + x], 3)];
      cairo_set_source_rgb(cr, c.r, c.g, c.b);
      cairo_rectangle(cr, fr.px(v.ox + x * vs), fr.py(v.oy + (y + 1) * vs), vs * scale + 0.5, vs * scale + 0.5);
      cairo_fill(cr);
    }
  std::size_t pi = 0;
  for (const auto& p : st.at("proxies")) {
    const Rgb c = hue(static_cast<std::size_t>(p.at("object").get<int>()));
    cairo_set_source_rgba(cr, c.r, c.g, c.b, 0.35);
    for (const auto& [x, y] : v.columns[pi]) {
      cairo_rectangle(cr, fr.px(v.ox + x * vs), fr.py(v.oy + (y + 1) * vs), vs * scale, vs * scale);
      cairo_fill(cr);
    }
    ++pi;
  }
}

// Object boxes and labels.
void drawObjects(cairo_t* cr, const Frame2d& fr, const json& st) {
  std::size_t k = 0;
  for (const auto& b : st.at("objects")) {
    const Rgb c = hue(k++);
    const double x0 = b.at("extent_min")[0].get<double>(), y0 = b.at("extent_min")[1].get<double>();
    const double x1 = b.at("extent_max")[0].get<double>(), y1 = b.at("extent_max")[1].get<double>();
    cairo_set_source_rgb(cr, c.r, c.g, c.b);
    cairo_set_line_width(cr, 1.5);
    cairo_rectangle(cr, fr.px(x0), fr.py(y1), (x1 - x0) * fr.scale, (y1 - y0) * fr.scale);
    cairo_stroke(cr);
    figures::text(cr, fr.px(x0) + 2, fr.py(y1) - 3, b.value("label", std::string()), 10);
  }
}

// Candidates as wedges of the horizontal field of view coloured by IG_geo, the floor set edged in
// black; the geometric choice and the chosen view drawn longer, in blue and orange.
void drawCandidates(cairo_t* cr, const Frame2d& fr, const StepView& v, double hfov_deg, const std::string& what) {
  const double half = hfov_deg * std::acos(-1.0) / 360.0;
  auto wedge = [&](const json& c, double len) {
    const Pose T = parsePoseTum(c.at("pose_tum").get<std::string>(), what + ": pose_tum");
    const Vec3f p = T.translation(), f = T.linear().col(2);
    const double a = std::atan2(f.y(), f.x());
    cairo_move_to(cr, fr.px(p.x()), fr.py(p.y()));
    cairo_line_to(cr, fr.px(p.x() + len * std::cos(a - half)), fr.py(p.y() + len * std::sin(a - half)));
    cairo_line_to(cr, fr.px(p.x() + len * std::cos(a + half)), fr.py(p.y() + len * std::sin(a + half)));
    cairo_close_path(cr);
    return Vec3f(p);
  };
  const json& cands = *v.cands;
  for (std::size_t i = 0; i < cands.size(); ++i) {
    const double t = v.ig_hi > v.ig_lo ? (cands[i].at("ig_geo").get<double>() - v.ig_lo) / (v.ig_hi - v.ig_lo) : 1.0;
    wedge(cands[i], 0.3);
    cairo_set_source_rgba(cr, 0.27 + 0.72 * t, 0.05 + 0.85 * t, 0.55 - 0.4 * t, 0.55);
    cairo_fill_preserve(cr);
    const bool in_floor = v.floor[i];
    cairo_set_source_rgb(cr, in_floor ? 0.0 : 0.5, in_floor ? 0.0 : 0.5, in_floor ? 0.0 : 0.5);
    cairo_set_line_width(cr, in_floor ? 1.5 : 0.5);
    cairo_stroke(cr);
  }
  for (const auto& [i, c] : {std::pair{v.geo, Rgb{0.25, 0.55, 1.0}}, std::pair{v.chosen, Rgb{1.0, 0.55, 0.1}}}) {
    const Vec3f p = wedge(cands.at(i), 0.6);
    cairo_set_source_rgba(cr, c.r, c.g, c.b, 0.8);
    cairo_fill(cr);
    cairo_arc(cr, fr.px(p.x()), fr.py(p.y()), 4, 0, 2 * std::acos(-1.0));
    cairo_fill(cr);
  }
}

void drawLegend(cairo_t* cr, const StepView& v, const json& st, const std::string& title) {
  cairo_set_source_rgb(cr, 0, 0, 0);
  figures::text(cr, 20, 20, title, 13);
  figures::text(cr, 20, 38,
                "occupancy at z " + figures::f2(st.contains("slice") ? st["slice"].value("z_m", v.oz) : v.oz) +
                    " m: grey unknown, white free, red occupied; tinted columns: proxy voxels, boxes: objects",
                10);
  figures::text(cr, 20, 54,
                "wedges: candidates, violet (low IG_geo) to yellow (high), black edge: floor set; blue: geometric "
                "choice, orange: chosen",
                10);
}

}  // namespace

void stepFigure(const nlohmann::json& st, double hfov_deg, const std::string& title, const std::filesystem::path& base,
                const std::string& what) {
  try {
    const StepView v = readStep(st);
    const Frame2d fr = frameOf(v, st, what);
    const double W = std::max(560.0, (fr.bx1 - fr.bx0) * fr.scale + 40), H = (fr.by1 - fr.by0) * fr.scale + 100;
    figures::saveFigure(base, W, H, [&](cairo_t* cr, double, double) {
      cairo_set_source_rgb(cr, 1, 1, 1);
      cairo_paint(cr);
      drawLayerAndProxies(cr, fr, v, st);
      drawObjects(cr, fr, st);
      drawCandidates(cr, fr, v, hfov_deg, what);
      drawLegend(cr, v, st, title);
    });
  } catch (const nlohmann::json::exception& e) {
    throw FormatError(what + ": a field of the planning step is missing or has the wrong type: " + e.what());
  }
}

}  // namespace occamview
