#pragma once
// Private: wall and room geometry of Sweet Home 3D homes (docs/scenes.md).
// All 2D work is in plan centimetres (y down); meshes come out in world metres (z up).

#include <vector>

#include "occamview/scene/mesh.h"
#include "occamview/scene/obj_model.h"
#include "occamview/scene/polygon2d.h"
#include "occamview/scene/scene.h"
#include "occamview/scene/sh3d_home.h"

namespace occamview {
class Sh3dLibrary;
}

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

/// A catalogue id without its vendor prefix ("eTeks#bed140x190" → "bed140x190").
std::string idSuffix(const std::string& catalog_id);

/// What one piece's mesh is built from: the piece, its model, the jar's built-in material table
/// and the model's own material libraries (searched first).
struct PieceMeshInput {
  const Piece* piece;
  const ObjModel* model;
  const MaterialTable* builtin;
  std::vector<const MaterialTable*> libs;
  double level_elevation;
};

/// The mesh of one piece in world metres (§3), coloured by the priority of §6; instance 0.
Mesh buildPieceMesh(const PieceMeshInput& in);

/// A staircase's hole (§5): its cut-out outline in world xy (cm, counter-clockwise seen from +z)
/// and the heights it spans. It cuts every floor whose level elevation lies in (bottom, top] and
/// every ceiling whose height lies in (bottom, top].
struct StairHole {
  poly2d::Polygon outline;
  double bottom = 0, top = 0;
};

/// The holes of every shown staircase: the piece's staircaseCutOutShape (or its catalogue
/// entry's), an outline of straight segments in the unit square of the footprint; a shape with
/// arcs is cut as the footprint's rectangle.
std::vector<StairHole> stairHoles(const Home& home, const Sh3dLibrary& lib);

/// Adds a room's floor (facing up), ceiling (facing down) and, above the lowest level, the slab
/// under the floor, with the holes of the staircases that cross them, labelled `label`.
void addRoomMeshes(const Home& home, const Room& room, Scene& scene, const std::string& label,
                   const std::vector<StairHole>& holes);

/// The synthetic walls that close a room cut out of its home: a strip `thickness_m` thick and as
/// high as the level outside every stretch of the outline (sampled every 5 cm) that none of
/// `walls` covers.
Mesh closureWalls(const Home& home, const Room& cut, const poly2d::Polygon& cut_poly, const std::vector<const Wall*>& walls,
                  double thickness_m);

}  // namespace occamview::sh3d
