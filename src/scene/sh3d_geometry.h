#pragma once
// Private: wall and room geometry of Sweet Home 3D homes (../shared/spec/sh3d.md §4, §5).
// All 2D work is in plan centimetres (y down); meshes come out in world metres (z up).

#include <vector>

#include "occamview/scene/mesh.h"
#include "occamview/scene/polygon2d.h"
#include "occamview/scene/sh3d_home.h"

namespace occamview::sh3d {

/// A rectangular hole request: the piece footprint (plan cm) and its vertical span (absolute cm).
struct Opening {
  const Piece* piece = nullptr;  ///< the door or window (footprint, angle, cut rule)
  double bottom = 0, top = 0;    ///< absolute elevation span, cm
};

/// Plan → world: p_W = (x, −y, elevation) / 100 (sh3d.md §1).
inline Vec3f planToWorld(double x, double y, double elevation_cm) {
  return {static_cast<float>(x / 100.0), static_cast<float>(-y / 100.0), static_cast<float>(elevation_cm / 100.0)};
}
Rgb8 colorFromArgb(std::uint32_t argb);

struct WallSpan {
  double bottom = 0, top_start = 0, top_end = 0;
};
WallSpan wallSpan(const Home& home, const Wall& wall);

/// The plan outline pieces of a wall: convex quads (left start, left end, right end, right start),
/// one for a straight wall, one per arc step for a round wall, mitred at joined ends.
std::vector<std::array<Vec2d, 4>> wallQuads(const Home& home, const Wall& wall);

/// Solid mesh of one wall with the openings cut (§4): instance 0, coloured by side.
Mesh buildWallMesh(const Home& home, const Wall& wall, const std::vector<Opening>& openings);

/// Footprint of a piece in plan cm: the rectangle (±w/2, ±d/2) rotated by `angle` about (x, y).
poly2d::Polygon pieceFootprint(const Piece& p, double extra_depth = 0.0);

}  // namespace occamview::sh3d
