#pragma once
// Triangle meshes with per-face colour and per-face instance id.

#include <array>
#include <cstdint>
#include <vector>

#include "occamview/core/aabb.h"
#include "occamview/core/pose.h"

namespace occamview {

using Rgb8 = std::array<std::uint8_t, 3>;

/// Triangle soup with shared vertices. Invariants (checked by validate()):
/// every index < positions.size(); face_colors and face_instance have one entry per triangle;
/// vertex_colors is empty or has one entry per vertex (then it is used for shading instead of
/// face_colors).
struct Mesh {
  std::vector<Vec3f> positions_W;                       ///< [V] metres
  std::vector<std::array<std::uint32_t, 3>> triangles;  ///< [F] counter-clockwise seen from the front
  std::vector<Rgb8> face_colors;                        ///< [F]
  std::vector<std::int32_t> face_instance;              ///< [F] instance id, >= 0
  std::vector<Rgb8> vertex_colors;                      ///< [V] or empty

  std::size_t numVertices() const { return positions_W.size(); }
  std::size_t numTriangles() const { return triangles.size(); }
  Aabb bounds() const;
  /// Total surface area in m².
  double area() const;
  /// Appends `other` (indices shifted). Vertex colours are kept only if both have them (or this
  /// mesh is empty).
  void append(const Mesh& other);
  /// Adds a triangle with its own three vertices.
  void addTriangle(const Vec3f& a, const Vec3f& b, const Vec3f& c, Rgb8 color, std::int32_t instance);
  /// Adds a planar quad a-b-c-d (two triangles a,b,c and a,c,d).
  void addQuad(const Vec3f& a, const Vec3f& b, const Vec3f& c, const Vec3f& d, Rgb8 color, std::int32_t instance);
  /// Applies a rigid or affine transform to every vertex (reverses winding if det < 0).
  void transform(const Eigen::Affine3f& T);
  /// 1 for each triangle of zero area (a repeated index, as a quad written (a, b, c, c), or
  /// collinear corners), 0 otherwise.
  std::vector<std::uint8_t> degenerateTriangles() const;
  /// Removes the triangles with drop[t] != 0 (and their face colours and instances), keeping the
  /// order of the rest; vertices stay. Returns how many were removed.
  std::size_t removeTriangles(const std::vector<std::uint8_t>& drop);
  /// Throws FormatError naming `what` when an invariant is broken.
  void validate(const std::string& what) const;
};

}  // namespace occamview
