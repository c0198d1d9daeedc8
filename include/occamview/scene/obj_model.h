#pragma once
// Wavefront OBJ models and MTL materials, as Sweet Home 3D's models use them.

#include <map>
#include <string>
#include <vector>

#include "occamview/core/pose.h"

namespace occamview {

struct ObjMaterial {
  Vec3f kd{0.7102f, 0.7020f, 0.6531f};  ///< SH3D's `default` material
  float opacity = 1.f;                  ///< `d`
};
using MaterialTable = std::map<std::string, ObjMaterial>;

/// Parses `.mtl` text (newmtl, Kd, d, Tr); other statements are ignored.
MaterialTable parseMtl(const std::string& text);

/// A triangulated OBJ model. Each triangle keeps the `usemtl` name and the group (`g`/`o`) name.
struct ObjModel {
  std::vector<Vec3f> vertices;
  std::vector<std::array<std::uint32_t, 3>> triangles;
  std::vector<std::uint32_t> triangle_material;  ///< index into material_names
  std::vector<std::uint32_t> triangle_group;     ///< index into group_names
  std::vector<std::string> material_names;
  std::vector<std::string> group_names;
  std::vector<std::string> mtllibs;  ///< `mtllib` file names, in order
};

/// Parses OBJ text (v, f with v/vt/vn forms and negative indices, usemtl, g, o, mtllib).
/// Polygons are fan-triangulated. Throws FormatError naming `what` and the line on bad input.
ObjModel parseObj(const std::string& text, const std::string& what);

}  // namespace occamview
