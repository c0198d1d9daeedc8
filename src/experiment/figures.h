#pragma once
// Figure helpers of `occamview report` (internal to src/experiment): Cairo drawing saved once as
// PNG and once as SVG by the same code, a palette, text and plot axes.

#include <cairo.h>

#include <filesystem>
#include <functional>
#include <string>
#include <vector>

namespace occamview::figures {

using Draw = std::function<void(cairo_t*, double w, double h)>;

/// Draws `draw` into base.png (and base.svg), each through a temporary file renamed into place.
void saveFigure(const std::filesystem::path& base, double w, double h, const Draw& draw, bool svg = true);

struct Rgb {
  double r, g, b;
};
inline constexpr Rgb kPalette[] = {{0.20, 0.40, 0.80}, {0.85, 0.20, 0.55}, {0.95, 0.55, 0.10},
                                   {0.20, 0.65, 0.30}, {0.50, 0.30, 0.75}, {0.40, 0.40, 0.40}};

/// Two decimals ("n/a" when not finite).
std::string f2(double v);
void text(cairo_t* cr, double x, double y, const std::string& s, double size = 12, bool centre = false);

struct Axes {
  double x0, y0, x1, y1;  // plot rectangle in pixels
  double xmin, xmax, ymin, ymax;
  double px(double x) const { return x0 + (x - xmin) / (xmax - xmin) * (x1 - x0); }
  double py(double y) const { return y1 - (y - ymin) / (ymax - ymin) * (y1 - y0); }
};

/// White background, frame, y grid with five steps, x ticks (labels with `xdecimals` decimals),
/// title and axis labels.
void drawAxes(cairo_t* cr, const Axes& a, const std::string& title, const std::string& xl, const std::string& yl,
              const std::vector<double>& xticks, int xdecimals = 0);

}  // namespace occamview::figures
