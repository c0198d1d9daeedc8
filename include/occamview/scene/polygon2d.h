#pragma once
// Small 2D polygon helpers for building meshes from plans (SH3D walls and rooms).

#include <array>
#include <optional>
#include <vector>

#include "occamview/core/pose.h"

namespace occamview::poly2d {

using Polygon = std::vector<Vec2d>;

/// Signed area (> 0 counter-clockwise).
double signedArea(const Polygon& p);
/// Even-odd point-in-polygon test.
bool contains(const Polygon& p, const Vec2d& q);
/// Intersection of the infinite lines a0-a1 and b0-b1; nullopt when (nearly) parallel.
std::optional<Vec2d> lineIntersection(const Vec2d& a0, const Vec2d& a1, const Vec2d& b0,
                                      const Vec2d& b1);
/// Triangulates a simple polygon (either winding, collinear and duplicate points allowed) by ear
/// clipping. Returns index triples into p, counter-clockwise. Degenerate remainders are dropped.
std::vector<std::array<std::uint32_t, 3>> triangulate(const Polygon& p);
/// Sutherland–Hodgman clip of `subject` by the convex polygon `clip` (either winding).
Polygon clipConvex(const Polygon& subject, const Polygon& clip);
/// Distance from q to the segment a-b.
double segmentDistance(const Vec2d& q, const Vec2d& a, const Vec2d& b);
/// Removes consecutive duplicates (within eps) and the closing duplicate.
Polygon cleaned(const Polygon& p, double eps = 1e-9);

}  // namespace occamview::poly2d
