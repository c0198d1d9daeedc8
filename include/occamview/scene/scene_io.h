#pragma once
// The native scene directory:
//   mesh.ply      binary PLY: vertex x,y,z [red,green,blue]; face vertex_indices, red,green,blue,
//                 object_id (int32, the instance id)
//   objects.json  [{id, class, structural, aabb_min, aabb_max, source_name}]
//   scene.json    {format, name, bounds_min, bounds_max, start_pose (TUM order), cameras, rooms,
//                  source, licence}
// writeSceneDir builds the directory next to its destination and renames it into place, so a
// failure never leaves a partial scene directory.

#include <string>

#include "occamview/scene/scene.h"

namespace occamview {

constexpr int kSceneFormatVersion = 1;

/// Writes `scene` to `dir`. An existing `dir` is replaced only when it is a scene directory (its
/// scene.json says "occamview-scene") and `overwrite` is set; an empty directory is filled; anything
/// else at `dir` (a file, a directory of other files) is refused with ConfigError and left as it is.
void writeSceneDir(const Scene& scene, const std::string& dir, bool overwrite = false);
/// Whether `dir` holds a scene directory this program wrote (scene.json with format occamview-scene).
bool isSceneDir(const std::string& dir);
/// Throws IoError / FormatError naming the file and field at fault.
Scene readSceneDir(const std::string& dir);

/// Mesh ↔ PLY (the mesh.ply layout above). `what` names the file in errors.
void writeMeshPly(const Mesh& mesh, const std::string& path);
Mesh readMeshPly(const std::string& path);

struct PlyData;
/// Mesh of a parsed PLY (vertex x,y,z [red,green,blue]; face vertex_indices [red,green,blue]
/// [object_id]); polygons are fan-triangulated. face_instance is set to 0 and the raw object_id
/// of each output triangle (0 when absent) goes to *face_ids when given. Without face colours,
/// a face takes its first vertex's colour.
Mesh meshFromPly(const PlyData& ply, const std::string& path, std::vector<std::int64_t>* face_ids);

}  // namespace occamview
