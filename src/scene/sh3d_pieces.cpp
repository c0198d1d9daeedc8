// Sweet Home 3D pieces → meshes: the piece transform (sh3d.md §3) and material colours (§6).

#include <algorithm>
#include <cmath>
#include <optional>

#include "occamview/core/aabb.h"
#include "sh3d_geometry.h"

namespace occamview::sh3d {
namespace {

// SH3D converts Kd to 8-bit colours by truncation (sh3d.md §6).
Rgb8 kdToRgb(const Vec3f& kd) {
  Rgb8 c;
  for (int i = 0; i < 3; ++i) {
    c[i] = static_cast<std::uint8_t>(std::clamp(static_cast<int>(kd[i] * 255.f), 0, 255));
  }
  return c;
}

using Mat4 = Eigen::Matrix4d;

Mat4 translate(double x, double y, double z) {
  Mat4 m = Mat4::Identity();
  m(0, 3) = x;
  m(1, 3) = y;
  m(2, 3) = z;
  return m;
}
Mat4 scale(double x, double y, double z) {
  Mat4 m = Mat4::Identity();
  m(0, 0) = x;
  m(1, 1) = y;
  m(2, 2) = z;
  return m;
}
Mat4 rotX(double a) {
  Mat4 m = Mat4::Identity();
  m(1, 1) = std::cos(a);
  m(1, 2) = -std::sin(a);
  m(2, 1) = std::sin(a);
  m(2, 2) = std::cos(a);
  return m;
}
Mat4 rotY(double a) {
  Mat4 m = Mat4::Identity();
  m(0, 0) = std::cos(a);
  m(0, 2) = std::sin(a);
  m(2, 0) = -std::sin(a);
  m(2, 2) = std::cos(a);
  return m;
}
Mat4 rotZ(double a) {
  Mat4 m = Mat4::Identity();
  m(0, 0) = std::cos(a);
  m(0, 1) = -std::sin(a);
  m(1, 0) = std::sin(a);
  m(1, 1) = std::cos(a);
  return m;
}

struct Box3 {
  Vec3d lo = Vec3d::Constant(1e300), hi = Vec3d::Constant(-1e300);
  void add(const Vec3d& p) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  Vec3d center() const { return (lo + hi) / 2; }
  Vec3d size() const { return hi - lo; }
};

// The piece transform of sh3d.md §3: OBJ model coordinates → world metres.
Mat4 pieceTransform(const Piece& p, const ObjModel& m, double level_elevation) {
  Box3 b;
  std::vector<char> used(m.vertices.size(), 0);
  for (const auto& t : m.triangles) {
    for (auto i : t) used[i] = 1;
  }
  for (std::size_t i = 0; i < m.vertices.size(); ++i) {
    if (used[i]) b.add(m.vertices[i].cast<double>());
  }
  const Mat4 C0 = translate(-b.center().x(), -b.center().y(), -b.center().z());
  Mat4 R = Mat4::Identity();
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) R(r, c) = p.model_rotation[static_cast<std::size_t>(3 * r + c)];
  }
  Box3 b2;
  const Mat4 RC = R * C0;
  for (std::size_t i = 0; i < m.vertices.size(); ++i) {
    if (used[i]) b2.add((RC * m.vertices[i].cast<double>().homogeneous()).head<3>());
  }
  Mat4 T2 = Mat4::Identity();
  if (p.model_centered_at_origin) T2 = translate(-b2.center().x(), -b2.center().y(), -b2.center().z());
  const Vec3d sz = b2.size().cwiseMax(Vec3d::Constant(1e-4));
  const Mat4 U = scale(1 / sz.x(), 1 / sz.y(), 1 / sz.z());
  const Mat4 S = scale(p.model_mirrored ? -p.width : p.width, p.height, p.depth);
  Mat4 H = S;
  double hh = p.height;
  if (std::abs(p.pitch) > 1e-9 || std::abs(p.roll) > 1e-9) {
    H = rotZ(-p.roll) * rotX(-p.pitch) * S;
    double ylo = 1e300, yhi = -1e300;
    for (int k = 0; k < 8; ++k) {
      const Eigen::Vector4d c = boxCorner(Vec3d(-0.5, -0.5, -0.5), Vec3d(0.5, 0.5, 0.5), k).homogeneous();
      const double y = (H * c).y();
      ylo = std::min(ylo, y);
      yhi = std::max(yhi, y);
    }
    hh = yhi - ylo;
  }
  const Mat4 place = translate(p.x, p.elevation + hh / 2 + level_elevation, p.y) * rotY(-p.angle);
  Mat4 A = Mat4::Zero();  // (X, Y, Z) SH3D → (X, −Z, Y) / 100 world
  A(0, 0) = 0.01;
  A(1, 2) = -0.01;
  A(2, 1) = 0.01;
  A(3, 3) = 1.0;
  return A * place * H * U * T2 * R * C0;
}

}  // namespace

Mesh buildPieceMesh(const PieceMeshInput& in) {
  const Piece& p = *in.piece;
  const ObjModel& m = *in.model;
  Mesh mesh;
  const Mat4 T = pieceTransform(p, m, in.level_elevation);
  mesh.positions_W.reserve(m.vertices.size());
  for (const auto& v : m.vertices) {
    mesh.positions_W.push_back((T * v.cast<double>().homogeneous()).head<3>().cast<float>());
  }
  // Colour per material name, by the priority of sh3d.md §6.
  std::vector<Rgb8> mat_color(m.material_names.size());
  for (std::size_t k = 0; k < m.material_names.size(); ++k) {
    const std::string& name = m.material_names[k];
    std::optional<Vec3f> kd;
    for (const auto* lib : in.libs) {
      if (auto it = lib->find(name); it != lib->end()) {
        kd = it->second.kd;
        break;
      }
    }
    if (!kd) {
      auto it = in.builtin->find(name);
      if (it == in.builtin->end()) it = in.builtin->find("default");
      kd = it != in.builtin->end() ? it->second.kd : ObjMaterial{}.kd;
    }
    Rgb8 c = kdToRgb(*kd);
    for (const auto& mo : p.materials) {
      if ((mo.name == name || (!mo.key.empty() && mo.key == name)) && mo.color && ((*mo.color >> 24) & 0xff) != 0) {
        c = colorFromArgb(*mo.color);
      }
    }
    mat_color[k] = c;
  }
  const bool flip = T.block<3, 3>(0, 0).determinant() < 0;
  for (std::size_t f = 0; f < m.triangles.size(); ++f) {
    auto t = m.triangles[f];
    if (flip) std::swap(t[1], t[2]);  // mirroring flips the winding (§3 step 4)
    mesh.triangles.push_back(t);
    Rgb8 c = mat_color[m.triangle_material[f]];
    if (p.color && !m.group_names[m.triangle_group[f]].starts_with("sweethome3d_window_pane")) {
      c = colorFromArgb(*p.color);
    }
    mesh.face_colors.push_back(c);
    mesh.face_instance.push_back(0);
  }
  return mesh;
}

}  // namespace occamview::sh3d
