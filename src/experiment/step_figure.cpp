#include "occamview/experiment/step_figure.h"

#include <algorithm>
#include <cmath>

#include "figures.h"
#include "occamview/core/error.h"
#include "occamview/core/pose.h"

namespace occamview {

void stepFigure(const nlohmann::json& st, double hfov_deg, const std::string& title, const std::filesystem::path& base,
                const std::string& what) {
  using figures::Rgb;
  try {
    const auto& g = st.at("grid");
    const int nx = g.at("dims")[0].get<int>(), ny = g.at("dims")[1].get<int>(), nz = g.at("dims")[2].get<int>();
    const double vs = g.at("voxel_size").get<double>();
    const double ox = g.at("origin")[0].get<double>(), oy = g.at("origin")[1].get<double>(), oz = g.at("origin")[2].get<double>();
    std::vector<std::uint8_t> layer(static_cast<std::size_t>(nx) * ny, 0);
    std::size_t at = 0;
    if (st.contains("slice"))
      for (const auto& r : st["slice"].at("states_rle")) {
        const int state = r[0].get<int>();
        const std::size_t n = r[1].get<std::size_t>();
        for (std::size_t k = 0; k < n && at < layer.size(); ++k) layer[at++] = static_cast<std::uint8_t>(state);
      }
    const auto& cands = st.at("candidates");
    const std::size_t chosen = st.at("chosen").get<std::size_t>(), geo = st.at("geometric_choice").get<std::size_t>();
    std::vector<bool> floor(cands.size(), false);
    for (const auto& f : st.at("floor")) floor.at(f.get<std::size_t>()) = true;
    double lo = 1e300, hi = -1e300;
    for (const auto& c : cands) {
      lo = std::min(lo, c.at("ig_geo").get<double>());
      hi = std::max(hi, c.at("ig_geo").get<double>());
    }
    // The picture covers what is known of the layer, the candidates and the boxes, 0.3 m around.
    double bx0 = 1e300, by0 = 1e300, bx1 = -1e300, by1 = -1e300;
    auto grow = [&](double x, double y) {
      bx0 = std::min(bx0, x), by0 = std::min(by0, y), bx1 = std::max(bx1, x), by1 = std::max(by1, y);
    };
    for (int y = 0; y < ny; ++y)
      for (int x = 0; x < nx; ++x)
        if (layer[static_cast<std::size_t>(y) * nx + x] != 0) grow(ox + (x + 0.5) * vs, oy + (y + 0.5) * vs);
    for (const auto& c : cands) {
      const Pose T = parsePoseTum(c.at("pose_tum").get<std::string>(), what + ": pose_tum");
      grow(T.translation().x(), T.translation().y());
    }
    for (const auto& b : st.at("objects")) {
      grow(b.at("extent_min")[0].get<double>(), b.at("extent_min")[1].get<double>());
      grow(b.at("extent_max")[0].get<double>(), b.at("extent_max")[1].get<double>());
    }
    bx0 -= 0.3, by0 -= 0.3, bx1 += 0.3, by1 += 0.3;
    const double scale = std::clamp(800.0 / std::max(bx1 - bx0, by1 - by0), 20.0, 400.0);  // pixels per metre
    const double W = std::max(560.0, (bx1 - bx0) * scale + 40), H = (by1 - by0) * scale + 100;
    // Proxy voxels seen from above: the (x, y) columns of each object, once each.
    std::vector<std::vector<std::pair<long, long>>> columns;
    for (const auto& p : st.at("proxies")) {
      std::vector<std::pair<long, long>> cols;
      for (const auto& l : p.at("voxels")) {
        const long i = l.get<long>();
        cols.emplace_back(i % nx, (i / nx) % ny);
      }
      std::sort(cols.begin(), cols.end());
      cols.erase(std::unique(cols.begin(), cols.end()), cols.end());
      columns.push_back(std::move(cols));
    }
    auto hue = [](std::size_t k) {  // distinct colours per object (golden-angle hues)
      const double h = std::fmod(k * 0.618034, 1.0) * 6.0;
      const double f = h - std::floor(h), q = 1 - f;
      const Rgb table[6] = {{1, f, 0}, {q, 1, 0}, {0, 1, f}, {0, q, 1}, {f, 0, 1}, {1, 0, q}};
      const Rgb c = table[static_cast<int>(h) % 6];
      return Rgb{0.15 + 0.7 * c.r, 0.15 + 0.7 * c.g, 0.15 + 0.7 * c.b};
    };
    figures::saveFigure(base, W, H, [&](cairo_t* cr, double, double) {
      // World x right, world y up in the picture.
      auto px = [&](double x) { return 20 + (x - bx0) * scale; };
      auto py = [&](double y) { return 70 + (by1 - y) * scale; };
      cairo_set_source_rgb(cr, 1, 1, 1);
      cairo_paint(cr);
      const Rgb colours[4] = {{0.62, 0.62, 0.62}, {0.97, 0.97, 0.95}, {0.86, 0.92, 0.98}, {0.45, 0.12, 0.12}};
      for (int y = 0; y < ny; ++y)
        for (int x = 0; x < nx; ++x) {
          const Rgb c = colours[std::min<int>(layer[static_cast<std::size_t>(y) * nx + x], 3)];
          cairo_set_source_rgb(cr, c.r, c.g, c.b);
          cairo_rectangle(cr, px(ox + x * vs), py(oy + (y + 1) * vs), vs * scale + 0.5, vs * scale + 0.5);
          cairo_fill(cr);
        }
      // Proxy columns, coloured by their object.
      std::size_t pi = 0;
      for (const auto& p : st.at("proxies")) {
        const Rgb c = hue(static_cast<std::size_t>(p.at("object").get<int>()));
        cairo_set_source_rgba(cr, c.r, c.g, c.b, 0.35);
        for (const auto& [x, y] : columns[pi]) {
          cairo_rectangle(cr, px(ox + x * vs), py(oy + (y + 1) * vs), vs * scale, vs * scale);
          cairo_fill(cr);
        }
        ++pi;
      }
      // Object boxes and labels.
      std::size_t k = 0;
      for (const auto& b : st.at("objects")) {
        const Rgb c = hue(k++);
        const double x0 = b.at("extent_min")[0].get<double>(), y0 = b.at("extent_min")[1].get<double>();
        const double x1 = b.at("extent_max")[0].get<double>(), y1 = b.at("extent_max")[1].get<double>();
        cairo_set_source_rgb(cr, c.r, c.g, c.b);
        cairo_set_line_width(cr, 1.5);
        cairo_rectangle(cr, px(x0), py(y1), (x1 - x0) * scale, (y1 - y0) * scale);
        cairo_stroke(cr);
        figures::text(cr, px(x0) + 2, py(y1) - 3, b.value("label", std::string()), 10);
      }
      // Candidates as wedges of the horizontal field of view, 0.35 m long.
      const double half = hfov_deg * std::acos(-1.0) / 360.0;
      auto wedge = [&](const nlohmann::json& c, double len) {
        const Pose T = parsePoseTum(c.at("pose_tum").get<std::string>(), what + ": pose_tum");
        const Vec3f p = T.translation(), f = T.linear().col(2);
        const double a = std::atan2(f.y(), f.x());
        cairo_move_to(cr, px(p.x()), py(p.y()));
        cairo_line_to(cr, px(p.x() + len * std::cos(a - half)), py(p.y() + len * std::sin(a - half)));
        cairo_line_to(cr, px(p.x() + len * std::cos(a + half)), py(p.y() + len * std::sin(a + half)));
        cairo_close_path(cr);
        return Vec3f(p);
      };
      for (std::size_t i = 0; i < cands.size(); ++i) {
        const double t = hi > lo ? (cands[i].at("ig_geo").get<double>() - lo) / (hi - lo) : 1.0;
        wedge(cands[i], 0.3);
        cairo_set_source_rgba(cr, 0.27 + 0.72 * t, 0.05 + 0.85 * t, 0.55 - 0.4 * t, 0.55);
        cairo_fill_preserve(cr);
        cairo_set_source_rgb(cr, floor[i] ? 0.0 : 0.5, floor[i] ? 0.0 : 0.5, floor[i] ? 0.0 : 0.5);
        cairo_set_line_width(cr, floor[i] ? 1.5 : 0.5);
        cairo_stroke(cr);
      }
      for (const auto& [i, c] : {std::pair{geo, Rgb{0.25, 0.55, 1.0}}, std::pair{chosen, Rgb{1.0, 0.55, 0.1}}}) {
        const Vec3f p = wedge(cands.at(i), 0.6);
        cairo_set_source_rgba(cr, c.r, c.g, c.b, 0.8);
        cairo_fill(cr);
        cairo_arc(cr, px(p.x()), py(p.y()), 4, 0, 2 * std::acos(-1.0));
        cairo_fill(cr);
      }
      cairo_set_source_rgb(cr, 0, 0, 0);
      figures::text(cr, 20, 20, title, 13);
      figures::text(cr, 20, 38,
                    "occupancy at z " + figures::f2(st.contains("slice") ? st["slice"].value("z_m", oz) : oz) +
                        " m: grey unknown, white free, red occupied; tinted columns: proxy voxels, boxes: objects",
                    10);
      figures::text(cr, 20, 54,
                    "wedges: candidates, violet (low IG_geo) to yellow (high), black edge: floor set; blue: geometric "
                    "choice, orange: chosen",
                    10);
      (void)nz;
    });
  } catch (const nlohmann::json::exception& e) {
    throw FormatError(what + ": a field of the planning step is missing or has the wrong type: " + e.what());
  }
}

}  // namespace occamview
