#pragma once

#include <algorithm>
#include <limits>

#include "occamview/core/pose.h"

namespace occamview {

/// Corner k (0..7) of the box [lo, hi]: bit 0 of k takes hi's x, bit 1 its y, bit 2 its z, so
/// corners k and k ^ 1, k ^ 2, k ^ 4 share an edge.
template <typename S>
Eigen::Matrix<S, 3, 1> boxCorner(const Eigen::Matrix<S, 3, 1>& lo, const Eigen::Matrix<S, 3, 1>& hi, int k) {
  return {k & 1 ? hi.x() : lo.x(), k & 2 ? hi.y() : lo.y(), k & 4 ? hi.z() : lo.z()};
}

/// Axis-aligned box [min, max]. A default-constructed box is empty (min > max).
struct Aabb {
  Vec3f min = Vec3f::Constant(std::numeric_limits<float>::infinity());
  Vec3f max = Vec3f::Constant(-std::numeric_limits<float>::infinity());

  bool empty() const { return (min.array() > max.array()).any(); }
  void extend(const Vec3f& p) {
    min = min.cwiseMin(p);
    max = max.cwiseMax(p);
  }
  void extend(const Aabb& b) {
    if (b.empty()) return;
    extend(b.min);
    extend(b.max);
  }
  Vec3f size() const { return empty() ? Vec3f::Zero() : Vec3f(max - min); }
  Vec3f center() const { return (min + max) / 2.f; }
  bool contains(const Vec3f& p) const { return (p.array() >= min.array()).all() && (p.array() <= max.array()).all(); }
  /// boxCorner(min, max, k).
  Vec3f corner(int k) const { return boxCorner(min, max, k); }
};

}  // namespace occamview
