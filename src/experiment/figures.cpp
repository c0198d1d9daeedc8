#include "figures.h"

#include <cairo-svg.h>

#include <cmath>
#include <sstream>

#include "occamview/core/angles.h"
#include "occamview/core/error.h"

namespace occamview::figures {

namespace fs = std::filesystem;

std::string f2(double v) {
  if (!std::isfinite(v)) return "n/a";
  std::ostringstream o;
  o.setf(std::ios::fixed);
  o.precision(2);
  o << v;
  return o.str();
}

void saveFigure(const fs::path& base, double w, double h, const Draw& draw, bool svg) {
  cairo_surface_t* png = cairo_image_surface_create(CAIRO_FORMAT_RGB24, static_cast<int>(w), static_cast<int>(h));
  cairo_t* cr = cairo_create(png);
  draw(cr, w, h);
  cairo_destroy(cr);
  const std::string tmp = base.string() + ".png.tmp";
  if (cairo_surface_write_to_png(png, tmp.c_str()) != CAIRO_STATUS_SUCCESS) {
    cairo_surface_destroy(png);
    throw IoError("cannot write " + tmp);
  }
  cairo_surface_destroy(png);
  fs::rename(tmp, base.string() + ".png");
  if (!svg) return;
  const std::string stmp = base.string() + ".svg.tmp";
  cairo_surface_t* s = cairo_svg_surface_create(stmp.c_str(), w, h);
  cr = cairo_create(s);
  draw(cr, w, h);
  cairo_destroy(cr);
  cairo_surface_finish(s);
  const bool ok = cairo_surface_status(s) == CAIRO_STATUS_SUCCESS;
  cairo_surface_destroy(s);
  if (!ok) throw IoError("cannot write " + stmp);
  fs::rename(stmp, base.string() + ".svg");
}

void text(cairo_t* cr, double x, double y, const std::string& s, double size, bool centre) {
  cairo_select_font_face(cr, "sans-serif", CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_NORMAL);
  cairo_set_font_size(cr, size);
  cairo_text_extents_t e;
  cairo_text_extents(cr, s.c_str(), &e);
  cairo_move_to(cr, centre ? x - e.width / 2 - e.x_bearing : x, y);
  cairo_show_text(cr, s.c_str());
}

void drawAxes(cairo_t* cr, const Axes& a, const std::string& title, const std::string& xl, const std::string& yl,
              const std::vector<double>& xticks, int xdecimals) {
  cairo_set_source_rgb(cr, 1, 1, 1);
  cairo_paint(cr);
  cairo_set_source_rgb(cr, 0, 0, 0);
  cairo_set_line_width(cr, 1);
  cairo_rectangle(cr, a.x0, a.y0, a.x1 - a.x0, a.y1 - a.y0);
  cairo_stroke(cr);
  for (double x : xticks) {
    const std::string label = xdecimals == 0 ? f2(x).substr(0, f2(x).find('.'))
                                             : f2(x).substr(0, f2(x).find('.') + 1 + static_cast<std::size_t>(xdecimals));
    text(cr, a.px(x), a.y1 + 16, label, 11, true);
  }
  for (int k = 0; k <= 5; ++k) {
    const double y = a.ymin + (a.ymax - a.ymin) * k / 5;
    cairo_set_source_rgb(cr, 0.9, 0.9, 0.9);
    cairo_move_to(cr, a.x0, a.py(y));
    cairo_line_to(cr, a.x1, a.py(y));
    cairo_stroke(cr);
    cairo_set_source_rgb(cr, 0, 0, 0);
    text(cr, a.x0 - 44, a.py(y) + 4, f2(y), 10);
  }
  text(cr, (a.x0 + a.x1) / 2, a.y0 - 10, title, 13, true);
  text(cr, (a.x0 + a.x1) / 2, a.y1 + 34, xl, 11, true);
  cairo_save(cr);
  cairo_translate(cr, 14, (a.y0 + a.y1) / 2);
  cairo_rotate(cr, -kPi / 2);
  text(cr, 0, 0, yl, 11, true);
  cairo_restore(cr);
}

}  // namespace occamview::figures
