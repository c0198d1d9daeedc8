#pragma once
// Loaders of the public data sets in their Habitat layouts (docs/backbone.md §8) and of
// generic unlabelled meshes.

#include <string>

#include "occamview/scene/scene.h"

namespace occamview {

/// Replica scene directory: mesh.ply (colour), habitat/mesh_semantic.ply (quads + per-face
/// object_id), habitat/info_semantic.json (classes, objects, id_to_label). Geometry and instance
/// ids come from the semantic mesh (both triangles of a quad keep its id); colours come from
/// mesh.ply when it has the same vertex count, else from the semantic mesh. Instance ids are
/// renumbered 0..N-1 in increasing Replica object id; ObjectInfo::source_name keeps
/// "replica:<id>". Objects whose label is negative or unknown get class "unlabeled" and count as
/// structural (they are not objects for Object Completion).
Scene loadReplica(const std::string& dir);

/// MP3D in the Habitat layout: dir/{scene}_semantic.ply (triangles, int object_id, −1 =
/// undefined) and dir/{scene}.house (C and O records). Class of an object: O record → category
/// index → C record → mpcat40 name. The .glb render asset is not needed for geometry.
Scene loadMp3d(const std::string& dir, const std::string& scene_id);

/// Any mesh file: PLY through the project's own reader, everything else (OBJ, GLB/glTF, OFF, STL,
/// ...) through assimp in a child process stopped after `timeout_s` (node transforms applied,
/// vertex colours kept, otherwise the material's diffuse colour per face). A malformed file, a
/// crash or hang of the importer, a vertex beyond kMaxCoordinateM or a mesh without area is a
/// FormatError naming the file. The importer's child may use at most `memory_share` of the
/// physical memory (its address space is limited); an OFF file's declared counts must fit its
/// size and its faces' indices its vertices before the importer sees it.
/// `up`: which axis of the file points up. kAuto takes the format's convention: y for glTF/GLB (by
/// its specification), FBX, COLLADA and IFC (assimp hands those over y-up), z for the rest (PLY,
/// OBJ, OFF, STL carry none; most scans and CAD exports are z-up). A y-up file is turned +90°
/// about x so that its up becomes the world's +z.
enum class UpAxis { kAuto, kY, kZ };
/// The importer child's default share of the physical memory: half, so that the rest of the
/// machine keeps running whatever a malformed file makes the importer allocate.
constexpr double kDefaultImportMemoryShare = 0.5;
Mesh loadMeshFile(const std::string& path, double timeout_s = 300.0, UpAxis up = UpAxis::kAuto,
                  double memory_share = kDefaultImportMemoryShare);
/// The axis kAuto picks for a file name (by its extension).
UpAxis upAxisOf(const std::string& path);
/// Coordinates farther than this from the origin are taken for wrong units or garbage (100 km).
constexpr double kMaxCoordinateM = 1e5;

/// A scene made of one unlabelled mesh: a single instance of class "unlabeled" (structural, so it
/// never counts as an object). Bounds = the mesh box.
Scene sceneFromMesh(Mesh mesh, const std::string& name, const std::string& source);

struct PropPlacement {
  std::string class_name = "prop";
  Vec3f base_center_W = Vec3f::Zero();  ///< where the bottom centre of the prop's box goes
  float size_m = 0.3f;                  ///< the largest side of the prop's box after scaling
  float yaw_rad = 0.f;                  ///< rotation about +z
  bool y_up = true;                     ///< the file is y-up (CGAL's meshes are); rotate to z-up
  Rgb8 color{200, 180, 150};            ///< used when the file has no colours
};

/// Places a mesh into the scene as one labelled, non-structural object; returns its id.
std::int32_t placeProp(Scene& scene, Mesh prop, const PropPlacement& placement);

/// Path of a scanned prop of Debian's libcgal-demo (bunny, armadillo, dragon, elephant) as
/// scripts/setup unpacks it. Throws NotFoundError listing the names.
std::string cgalPropPath(const std::string& name);

}  // namespace occamview
