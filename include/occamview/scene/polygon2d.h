#pragma once
// Small 2D polygon helpers for building meshes from plans (SH3D walls and rooms).

#include <array>
#include <optional>
#include <string>
#include <vector>

#include "occamview/core/pose.h"

namespace occamview::poly2d {

using Polygon = std::vector<Vec2d>;

/// Signed area (> 0 counter-clockwise).
double signedArea(const Polygon& p);
/// Even-odd point-in-polygon test.
bool contains(const Polygon& p, const Vec2d& q);
/// Intersection of the infinite lines a0-a1 and b0-b1; nullopt when (nearly) parallel.
std::optional<Vec2d> lineIntersection(const Vec2d& a0, const Vec2d& a1, const Vec2d& b0, const Vec2d& b1);
/// Triangulates a simple polygon (either winding, collinear and duplicate points allowed) by ear
/// clipping. Returns index triples into p, counter-clockwise. Degenerate remainders are dropped.
std::vector<std::array<std::uint32_t, 3>> triangulate(const Polygon& p);
/// Sutherland–Hodgman clip of `subject` by the convex polygon `clip` (either winding).
Polygon clipConvex(const Polygon& subject, const Polygon& clip);
/// The part of `subject` (convex) left of the directed line a→b (cross(a, b, p) >= 0).
Polygon clipHalfPlane(const Polygon& subject, const Vec2d& a, const Vec2d& b);
/// subject \ hole for convex `subject` and convex `hole` (either winding) as disjoint convex
/// pieces: piece i is what lies inside the hole's edges 0..i−1 and outside edge i. Pieces
/// thinner than `eps` in area are dropped.
std::vector<Polygon> subtractConvex(const Polygon& subject, const Polygon& hole, double eps = 1e-12);
/// pieces \ hole for convex pieces and any simple `hole` (triangulated, each triangle subtracted
/// in turn). `source` (optional, one entry per piece) is carried to the output pieces.
std::vector<Polygon> subtract(const std::vector<Polygon>& pieces, const Polygon& hole, std::vector<std::size_t>* source = nullptr,
                              double eps = 1e-12);
/// The points of an SVG path of straight segments (commands M m L l H h V v Z z, numbers
/// separated by spaces or commas); nullopt when it uses any other command (arcs, curves) or is
/// malformed. Sweet Home 3D writes cut-out shapes this way, in the unit square of a footprint.
std::optional<Polygon> parseSvgPolyline(const std::string& path);
/// Distance from q to the segment a-b.
double segmentDistance(const Vec2d& q, const Vec2d& a, const Vec2d& b);
/// Removes consecutive duplicates (within eps) and the closing duplicate.
Polygon cleaned(const Polygon& p, double eps = 1e-9);

}  // namespace occamview::poly2d
