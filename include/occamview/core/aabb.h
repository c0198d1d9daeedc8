#pragma once

#include <algorithm>
#include <limits>

#include "occamview/core/pose.h"

namespace occamview {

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
};

}  // namespace occamview
