#include "occamview/scene/obj_model.h"

#include <charconv>
#include <sstream>

#include "occamview/core/error.h"
#include "occamview/scene/polygon2d.h"

namespace occamview {

MaterialTable parseMtl(const std::string& text) {
  MaterialTable table;
  std::istringstream in(text);
  std::string line;
  ObjMaterial* cur = nullptr;
  while (std::getline(in, line)) {
    std::istringstream ls(line);
    std::string kw;
    ls >> kw;
    if (kw == "newmtl") {
      std::string name;
      ls >> name;
      cur = &table[name];
      *cur = ObjMaterial{};
    } else if (cur && kw == "Kd") {
      ls >> cur->kd.x() >> cur->kd.y() >> cur->kd.z();
    } else if (cur && kw == "d") {
      ls >> cur->opacity;
    } else if (cur && kw == "Tr") {
      float tr = 0.f;
      ls >> tr;
      cur->opacity = 1.f - tr;
    }
  }
  return table;
}

namespace {
std::uint32_t internName(std::vector<std::string>& names, const std::string& n) {
  for (std::size_t i = 0; i < names.size(); ++i) {
    if (names[i] == n) return static_cast<std::uint32_t>(i);
  }
  names.push_back(n);
  return static_cast<std::uint32_t>(names.size() - 1);
}
// Triangulates one polygonal face. Triangles and convex faces fan; other polygons (SH3D models
// have non-convex frame outlines, where a fan would fill the hole) are ear-clipped in the plane of
// their Newell normal, keeping the face's winding.
std::vector<std::array<std::uint32_t, 3>> triangulateFace(const std::vector<Vec3f>& v, const std::vector<long>& idx) {
  std::vector<std::array<std::uint32_t, 3>> out;
  const std::size_t n = idx.size();
  if (n < 3) return out;
  auto fan = [&]() {
    for (std::size_t k = 1; k + 1 < n; ++k) {
      out.push_back(
          {static_cast<std::uint32_t>(idx[0]), static_cast<std::uint32_t>(idx[k]), static_cast<std::uint32_t>(idx[k + 1])});
    }
    return out;
  };
  if (n == 3) return fan();
  Vec3d normal = Vec3d::Zero();
  for (std::size_t i = 0; i < n; ++i) {
    const Vec3d a = v[idx[i]].cast<double>(), b = v[idx[(i + 1) % n]].cast<double>();
    normal += Vec3d((a.y() - b.y()) * (a.z() + b.z()), (a.z() - b.z()) * (a.x() + b.x()), (a.x() - b.x()) * (a.y() + b.y()));
  }
  if (normal.norm() < 1e-20) return fan();
  normal.normalize();
  const Vec3d ax = (std::abs(normal.x()) < 0.9 ? Vec3d::UnitX() : Vec3d::UnitY()).cross(normal).normalized();
  const Vec3d ay = normal.cross(ax);
  poly2d::Polygon p;
  for (std::size_t i = 0; i < n; ++i) {
    const Vec3d q = v[idx[i]].cast<double>();
    p.emplace_back(q.dot(ax), q.dot(ay));  // counter-clockwise when the face winds about normal
  }
  bool convex = true;
  for (std::size_t i = 0; i < n && convex; ++i) {
    const Vec2d &a = p[i], &b = p[(i + 1) % n], &c = p[(i + 2) % n];
    convex = (b - a).x() * (c - b).y() - (b - a).y() * (c - b).x() >= -1e-12;
  }
  if (convex) return fan();
  for (const auto& t : poly2d::triangulate(p)) {
    out.push_back(
        {static_cast<std::uint32_t>(idx[t[0]]), static_cast<std::uint32_t>(idx[t[1]]), static_cast<std::uint32_t>(idx[t[2]])});
  }
  return out;
}

}  // namespace

ObjModel parseObj(const std::string& text, const std::string& what) {
  ObjModel m;
  std::uint32_t mat = internName(m.material_names, "default");
  std::uint32_t grp = internName(m.group_names, "");
  std::size_t pos = 0, line_no = 0;
  std::vector<long> idx;
  std::string line;
  while (pos < text.size()) {
    std::size_t e = text.find('\n', pos);
    if (e == std::string::npos) e = text.size();
    line.assign(text, pos, e - pos);
    pos = e + 1;
    ++line_no;
    // Lines ending in '\' continue on the next line.
    while (!line.empty() && (line.back() == '\\' || line.back() == '\r')) {
      if (line.back() == '\r') {
        line.pop_back();
        continue;
      }
      line.pop_back();
      if (pos >= text.size()) break;
      std::size_t e2 = text.find('\n', pos);
      if (e2 == std::string::npos) e2 = text.size();
      line.append(text, pos, e2 - pos);
      pos = e2 + 1;
      ++line_no;
    }
    if (line.size() < 2 || line[0] == '#') continue;
    if (line[0] == 'v' && line[1] == ' ') {
      std::istringstream ls(line.substr(2));
      Vec3f v;
      if (!(ls >> v.x() >> v.y() >> v.z())) {
        throw FormatError(what + ":" + std::to_string(line_no) + ": malformed vertex '" + line + "'");
      }
      m.vertices.push_back(v);
    } else if (line[0] == 'f' && (line[1] == ' ' || line[1] == '\t')) {
      idx.clear();
      std::istringstream ls(line.substr(2));
      std::string tok;
      while (ls >> tok) {
        long vi = 0;
        const auto slash = tok.find('/');
        const std::string vs = tok.substr(0, slash);
        auto [p, ec] = std::from_chars(vs.data(), vs.data() + vs.size(), vi);
        if (ec != std::errc() || vi == 0) {
          throw FormatError(what + ":" + std::to_string(line_no) + ": malformed face index '" + tok + "'");
        }
        const long n = static_cast<long>(m.vertices.size());
        const long abs = vi > 0 ? vi - 1 : n + vi;
        if (abs < 0 || abs >= n) {
          throw FormatError(what + ":" + std::to_string(line_no) + ": face index " + std::to_string(vi) + " out of range (" +
                            std::to_string(n) + " vertices so far)");
        }
        idx.push_back(abs);
      }
      for (const auto& t : triangulateFace(m.vertices, idx)) {
        m.triangles.push_back(t);
        m.triangle_material.push_back(mat);
        m.triangle_group.push_back(grp);
      }
    } else {
      std::istringstream ls(line);
      std::string kw, arg;
      ls >> kw;
      std::getline(ls >> std::ws, arg);
      while (!arg.empty() && (arg.back() == ' ' || arg.back() == '\t')) arg.pop_back();
      if (kw == "usemtl")
        mat = internName(m.material_names, arg);
      else if (kw == "g" || kw == "o")
        grp = internName(m.group_names, arg);
      else if (kw == "mtllib")
        m.mtllibs.push_back(arg);
    }
  }
  return m;
}

}  // namespace occamview
