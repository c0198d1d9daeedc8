#pragma once
// A scene: one triangle mesh with per-triangle instance ids, the object table, bounds, a start
// pose, and where it came from.

#include <optional>
#include <string>
#include <vector>

#include "occamview/core/aabb.h"
#include "occamview/core/pose.h"
#include "occamview/scene/mesh.h"

namespace occamview {

/// One instance of the scene. Structural = building element (wall, floor, ceiling, door, window,
/// stairs, railing, roof, beam, column); everything else is an object (docs/scenes.md, Classes).
struct ObjectInfo {
  std::int32_t id = 0;     ///< instance id used in Mesh::face_instance
  std::string class_name;  ///< e.g. "chair", "wall"
  bool structural = false;
  Aabb aabb_W;              ///< box of the instance's triangles (empty when it has none)
  std::string source_name;  ///< the name in the source data (SH3D piece name, raw category)
};

/// A named viewpoint stored with the scene (SH3D stored cameras).
struct NamedPose {
  std::string name;
  Pose T_W_C = Pose::Identity();
  double hfov_rad = 0.0;  ///< 0 when the source gives none
};

/// A room footprint (SH3D room polygon), used for start poses and floor-relative heights.
struct RoomInfo {
  std::string name;
  std::vector<Vec2f> polygon_W;  ///< xy, metres, either winding
  float floor_z_m = 0.f;         ///< floor height of the room's level
  float ceiling_z_m = 2.5f;
  double area_m2() const;
  bool containsXy(const Vec2f& p) const;
  /// Mean of the polygon's vertices (zero for an empty polygon).
  Vec2f vertexCentroid() const;
};

struct Scene {
  std::string name;
  Mesh mesh;
  std::vector<ObjectInfo> objects;  ///< one per instance id; objects[i].id == i
  Aabb bounds_W;                    ///< the region to explore (a home's walls, not its garden)
  Pose start_T_W_C = Pose::Identity();
  std::vector<NamedPose> cameras;
  std::vector<RoomInfo> rooms;
  std::string source;   ///< e.g. "sweethome3d 7.0.2: Studio.xml"
  std::string licence;  ///< licence of the source data

  /// Recomputes every ObjectInfo::aabb_W from the mesh.
  void recomputeObjectBoxes();
  /// Adds an object table entry with the next free id and returns the id.
  std::int32_t addObject(const std::string& class_name, bool structural, const std::string& source_name = {});
  /// Appends a labelled mesh (all its faces get a new instance) and returns the instance id.
  std::int32_t addLabelledMesh(Mesh part, const std::string& class_name, bool structural, const std::string& source_name = {});
  /// Throws FormatError naming `what` when the mesh or the object table is inconsistent.
  void validate(const std::string& what) const;
};

/// True for the structural classes (docs/scenes.md, Classes; case-insensitive, substring match on the
/// words wall, floor, ceiling, door, window, stair, railing, roof, beam, column).
bool isStructuralClass(const std::string& class_name);

/// The start pose rule: centre of the largest room at 1.5 m above its floor, looking along +x;
/// the bounds' centre at 1.5 m above bounds.min.z when there are no rooms.
Pose defaultStartPose(const Scene& scene);

/// A view sweep for observing a scene without planning: at 1.5 m above the floor of each room's
/// vertex centroid (the start pose's position when there are no rooms), 12 headings 30° apart at
/// pitches of −0.6, −0.2 and +0.2 (the forward vector's z before normalisation). 36 poses a room.
std::vector<Pose> roomSweepPoses(const Scene& scene);

}  // namespace occamview
