#include "occamview/scene/mesh.h"

#include <string>

#include "occamview/core/error.h"

namespace occamview {

Aabb Mesh::bounds() const {
  Aabb b;
  for (const auto& p : positions_W) b.extend(p);
  return b;
}

double Mesh::area() const {
  double a = 0.0;
  for (const auto& t : triangles) {
    const Vec3d p0 = positions_W[t[0]].cast<double>();
    const Vec3d p1 = positions_W[t[1]].cast<double>();
    const Vec3d p2 = positions_W[t[2]].cast<double>();
    a += 0.5 * (p1 - p0).cross(p2 - p0).norm();
  }
  return a;
}

void Mesh::append(const Mesh& other) {
  const bool keep_vertex_colors = (positions_W.empty() || !vertex_colors.empty()) && !other.vertex_colors.empty();
  const auto offset = static_cast<std::uint32_t>(positions_W.size());
  positions_W.insert(positions_W.end(), other.positions_W.begin(), other.positions_W.end());
  for (const auto& t : other.triangles) {
    triangles.push_back({t[0] + offset, t[1] + offset, t[2] + offset});
  }
  face_colors.insert(face_colors.end(), other.face_colors.begin(), other.face_colors.end());
  face_instance.insert(face_instance.end(), other.face_instance.begin(), other.face_instance.end());
  if (keep_vertex_colors) {
    vertex_colors.insert(vertex_colors.end(), other.vertex_colors.begin(), other.vertex_colors.end());
  } else {
    vertex_colors.clear();
  }
}

void Mesh::addTriangle(const Vec3f& a, const Vec3f& b, const Vec3f& c, Rgb8 color, std::int32_t instance) {
  const auto i = static_cast<std::uint32_t>(positions_W.size());
  positions_W.push_back(a);
  positions_W.push_back(b);
  positions_W.push_back(c);
  triangles.push_back({i, i + 1, i + 2});
  face_colors.push_back(color);
  face_instance.push_back(instance);
  vertex_colors.clear();
}

void Mesh::addQuad(const Vec3f& a, const Vec3f& b, const Vec3f& c, const Vec3f& d, Rgb8 color, std::int32_t instance) {
  const auto i = static_cast<std::uint32_t>(positions_W.size());
  positions_W.insert(positions_W.end(), {a, b, c, d});
  triangles.push_back({i, i + 1, i + 2});
  triangles.push_back({i, i + 2, i + 3});
  face_colors.insert(face_colors.end(), {color, color});
  face_instance.insert(face_instance.end(), {instance, instance});
  vertex_colors.clear();
}

void Mesh::transform(const Eigen::Affine3f& T) {
  for (auto& p : positions_W) p = T * p;
  if (T.linear().determinant() < 0.f) {
    for (auto& t : triangles) std::swap(t[1], t[2]);
  }
}

void Mesh::validate(const std::string& what) const {
  const std::size_t nv = positions_W.size();
  if (face_colors.size() != triangles.size() || face_instance.size() != triangles.size()) {
    throw FormatError(what + ": " + std::to_string(triangles.size()) + " triangles but " + std::to_string(face_colors.size()) +
                      " face colours and " + std::to_string(face_instance.size()) + " face instance ids");
  }
  if (!vertex_colors.empty() && vertex_colors.size() != nv) {
    throw FormatError(what + ": " + std::to_string(vertex_colors.size()) + " vertex colours for " + std::to_string(nv) +
                      " vertices");
  }
  for (std::size_t f = 0; f < triangles.size(); ++f) {
    for (auto i : triangles[f]) {
      if (i >= nv) {
        throw FormatError(what + ": triangle " + std::to_string(f) + " has vertex index " + std::to_string(i) +
                          " >= vertex count " + std::to_string(nv));
      }
    }
    if (face_instance[f] < 0) {
      throw FormatError(what + ": triangle " + std::to_string(f) + " has negative instance id " +
                        std::to_string(face_instance[f]));
    }
  }
  for (std::size_t v = 0; v < nv; ++v) {
    if (!positions_W[v].allFinite()) {
      throw FormatError(what + ": vertex " + std::to_string(v) + " is not finite");
    }
  }
}

std::vector<std::uint8_t> Mesh::degenerateTriangles() const {
  std::vector<std::uint8_t> out(triangles.size(), 0);
  for (std::size_t t = 0; t < triangles.size(); ++t) {
    const auto& [a, b, c] = triangles[t];
    if (a == b || b == c || a == c) {
      out[t] = 1;
      continue;
    }
    const Vec3d pa = positions_W[a].cast<double>(), pb = positions_W[b].cast<double>(), pc = positions_W[c].cast<double>();
    out[t] = (pb - pa).cross(pc - pa).squaredNorm() == 0.0 ? 1 : 0;
  }
  return out;
}

std::size_t Mesh::removeTriangles(const std::vector<std::uint8_t>& drop) {
  std::size_t w = 0;
  for (std::size_t t = 0; t < triangles.size(); ++t) {
    if (t < drop.size() && drop[t]) continue;
    triangles[w] = triangles[t];
    face_colors[w] = face_colors[t];
    face_instance[w] = face_instance[t];
    ++w;
  }
  const std::size_t removed = triangles.size() - w;
  triangles.resize(w);
  face_colors.resize(w);
  face_instance.resize(w);
  return removed;
}

}  // namespace occamview
