#include "occamview/scene/scene.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <numbers>

#include "occamview/core/error.h"

namespace occamview {

double RoomInfo::area_m2() const {
  double a = 0.0;
  for (std::size_t i = 0; i < polygon_W.size(); ++i) {
    const Vec2f& p = polygon_W[i];
    const Vec2f& q = polygon_W[(i + 1) % polygon_W.size()];
    a += static_cast<double>(p.x()) * q.y() - static_cast<double>(q.x()) * p.y();
  }
  return std::abs(a) / 2.0;
}

bool RoomInfo::containsXy(const Vec2f& p) const {
  bool inside = false;
  for (std::size_t i = 0, j = polygon_W.size() - 1; i < polygon_W.size(); j = i++) {
    const Vec2f& a = polygon_W[i];
    const Vec2f& b = polygon_W[j];
    if ((a.y() > p.y()) != (b.y() > p.y()) && p.x() < (b.x() - a.x()) * (p.y() - a.y()) / (b.y() - a.y()) + a.x()) {
      inside = !inside;
    }
  }
  return inside;
}

Vec2f RoomInfo::vertexCentroid() const {
  Vec2f c = Vec2f::Zero();
  for (const auto& p : polygon_W) c += p;
  return polygon_W.empty() ? c : Vec2f(c / static_cast<float>(polygon_W.size()));
}

void Scene::recomputeObjectBoxes() {
  for (auto& o : objects) o.aabb_W = Aabb{};
  for (std::size_t f = 0; f < mesh.triangles.size(); ++f) {
    const auto id = mesh.face_instance[f];
    if (id < 0 || static_cast<std::size_t>(id) >= objects.size()) continue;
    for (auto i : mesh.triangles[f]) objects[id].aabb_W.extend(mesh.positions_W[i]);
  }
}

std::int32_t Scene::addObject(const std::string& class_name, bool structural, const std::string& source_name) {
  ObjectInfo o;
  o.id = static_cast<std::int32_t>(objects.size());
  o.class_name = class_name;
  o.structural = structural;
  o.source_name = source_name;
  objects.push_back(o);
  return o.id;
}

std::int32_t Scene::addLabelledMesh(Mesh part, const std::string& class_name, bool structural, const std::string& source_name) {
  const std::int32_t id = addObject(class_name, structural, source_name);
  std::fill(part.face_instance.begin(), part.face_instance.end(), id);
  for (std::size_t f = 0; f < part.triangles.size(); ++f) {
    for (auto i : part.triangles[f]) objects[id].aabb_W.extend(part.positions_W[i]);
  }
  mesh.append(part);
  return id;
}

void Scene::validate(const std::string& what) const {
  mesh.validate(what);
  for (std::size_t i = 0; i < objects.size(); ++i) {
    if (objects[i].id != static_cast<std::int32_t>(i)) {
      throw FormatError(what + ": object table entry " + std::to_string(i) + " has id " + std::to_string(objects[i].id) +
                        " (ids must be 0..N-1 in order)");
    }
    if (objects[i].class_name.empty()) {
      throw FormatError(what + ": object " + std::to_string(i) + " has an empty class name");
    }
  }
  for (std::size_t f = 0; f < mesh.face_instance.size(); ++f) {
    if (static_cast<std::size_t>(mesh.face_instance[f]) >= objects.size()) {
      throw FormatError(what + ": triangle " + std::to_string(f) + " has instance id " + std::to_string(mesh.face_instance[f]) +
                        " not in the object table (" + std::to_string(objects.size()) + " objects)");
    }
  }
  if (bounds_W.empty()) throw FormatError(what + ": scene bounds are empty");
}

bool isStructuralClass(const std::string& class_name) {
  std::string s = class_name;
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return std::tolower(c); });
  for (const char* w : {"wall", "floor", "ceiling", "door", "window", "stair", "railing", "roof", "beam", "column"}) {
    if (s.find(w) != std::string::npos) return true;
  }
  return false;
}

Pose defaultStartPose(const Scene& scene) {
  const RoomInfo* best = nullptr;
  for (const auto& r : scene.rooms) {
    if (r.polygon_W.size() >= 3 && (!best || r.area_m2() > best->area_m2())) best = &r;
  }
  Vec3f eye;
  if (best) {
    // Area centroid of the polygon; falls back to the vertex mean for degenerate polygons.
    double a = 0, cx = 0, cy = 0;
    const auto& P = best->polygon_W;
    for (std::size_t i = 0; i < P.size(); ++i) {
      const Vec2d p = P[i].cast<double>(), q = P[(i + 1) % P.size()].cast<double>();
      const double c = p.x() * q.y() - q.x() * p.y();
      a += c;
      cx += (p.x() + q.x()) * c;
      cy += (p.y() + q.y()) * c;
    }
    Vec2f c2;
    if (std::abs(a) > 1e-9) {
      c2 = Vec2f(static_cast<float>(cx / (3 * a)), static_cast<float>(cy / (3 * a)));
    } else {
      c2 = Vec2f::Zero();
      for (const auto& p : P) c2 += p;
      c2 /= static_cast<float>(P.size());
    }
    eye = Vec3f(c2.x(), c2.y(), best->floor_z_m + 1.5f);
  } else {
    const Vec3f c = scene.bounds_W.center();
    eye = Vec3f(c.x(), c.y(), scene.bounds_W.min.z() + 1.5f);
  }
  return lookAt(eye, Vec3f::UnitX());
}

std::vector<Pose> roomSweepPoses(const Scene& scene) {
  std::vector<Vec3f> eyes;
  for (const auto& r : scene.rooms) {
    const Vec2f c = r.vertexCentroid();
    eyes.emplace_back(c.x(), c.y(), r.floor_z_m + 1.5f);
  }
  if (eyes.empty()) eyes.push_back(scene.start_T_W_C.translation());
  std::vector<Pose> out;
  for (const auto& e : eyes) {
    for (int k = 0; k < 12; ++k) {
      for (float pitch : {-0.6f, -0.2f, 0.2f}) {
        const float a = static_cast<float>(k * std::numbers::pi / 6);
        out.push_back(lookAt(e, Vec3f(std::cos(a), std::sin(a), pitch)));
      }
    }
  }
  return out;
}

}  // namespace occamview
