#pragma once
// Pinhole camera model (no distortion). Pixel (u, v) has its centre at integer coordinates:
// u = fx * x / z + cx, with u in [0, width) addressing column floor(u + 0.5).

#include <cmath>
#include <string>

#include "occamview/core/pose.h"

namespace occamview {

struct PinholeCamera {
  int width = 300;    ///< pixels
  int height = 170;   ///< pixels
  float fx = 150.f;   ///< focal length in pixels, x
  float fy = 150.f;   ///< focal length in pixels, y
  float cx = 149.5f;  ///< principal point, pixels
  float cy = 84.5f;   ///< principal point, pixels

  /// docs/backbone.md §1 deviation (CPU): ActiveGAMER's hfov 90° geometry at a quarter resolution.
  static PinholeCamera activeGamerQuarter() { return {}; }
  /// docs/backbone.md §1: ActiveGAMER's full 680x1200 camera.
  static PinholeCamera activeGamerFull() { return {1200, 680, 600.f, 600.f, 599.5f, 339.5f}; }
  /// Camera of width x height pixels with horizontal field of view hfov_rad, square pixels and the
  /// principal point at the image centre.
  static PinholeCamera fromHfov(int width, int height, double hfov_rad);

  /// Throws ConfigError naming `what` if sizes or focal lengths are not positive.
  void validate(const std::string& what) const;

  double hfovRad() const { return 2.0 * std::atan(width / (2.0 * fx)); }

  /// Pixel coordinates of a camera-frame point (z must be > 0).
  Vec2f project(const Vec3f& p_C) const { return {fx * p_C.x() / p_C.z() + cx, fy * p_C.y() / p_C.z() + cy}; }
  /// Camera-frame point at z-depth `depth_m` through pixel (u, v).
  Vec3f unproject(const Vec2f& uv, float depth_m) const {
    return {(uv.x() - cx) / fx * depth_m, (uv.y() - cy) / fy * depth_m, depth_m};
  }
  /// Ray direction through (u, v) with unit z component: t along it equals z-depth.
  Vec3f rayDirection(float u, float v) const { return {(u - cx) / fx, (v - cy) / fy, 1.f}; }
};

}  // namespace occamview
