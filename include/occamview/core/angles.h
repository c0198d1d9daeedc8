#pragma once
// π and the degree/radian conversions, written once: deg·π/180 and rad·180/π in that order (the
// rounding of every conversion in the project).

#include <numbers>

namespace occamview {

inline constexpr double kPi = std::numbers::pi;

constexpr double degToRad(double deg) { return deg * kPi / 180.0; }
constexpr double radToDeg(double rad) { return rad * 180.0 / kPi; }

}  // namespace occamview
