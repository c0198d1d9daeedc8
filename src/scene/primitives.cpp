#include "occamview/scene/primitives.h"

#include <cmath>
#include <numbers>

namespace occamview {

Mesh makeCube(const Vec3f& mn, float s, Rgb8 c) {
  Mesh m;
  const Vec3f mx = mn + Vec3f::Constant(s);
  auto P = [&](int x, int y, int z) { return Vec3f(x ? mx.x() : mn.x(), y ? mx.y() : mn.y(), z ? mx.z() : mn.z()); };
  m.addQuad(P(0, 0, 0), P(0, 1, 0), P(1, 1, 0), P(1, 0, 0), c, 0);  // -z
  m.addQuad(P(0, 0, 1), P(1, 0, 1), P(1, 1, 1), P(0, 1, 1), c, 0);  // +z
  m.addQuad(P(0, 0, 0), P(1, 0, 0), P(1, 0, 1), P(0, 0, 1), c, 0);  // -y
  m.addQuad(P(0, 1, 0), P(0, 1, 1), P(1, 1, 1), P(1, 1, 0), c, 0);  // +y
  m.addQuad(P(0, 0, 0), P(0, 0, 1), P(0, 1, 1), P(0, 1, 0), c, 0);  // -x
  m.addQuad(P(1, 0, 0), P(1, 1, 0), P(1, 1, 1), P(1, 0, 1), c, 0);  // +x
  return m;
}

Mesh makeSphere(const Vec3f& center, float r, int stacks, int slices, Rgb8 c) {
  Mesh m;
  auto P = [&](int i, int j) {
    const double th = std::numbers::pi * i / stacks, ph = 2 * std::numbers::pi * j / slices;
    return Vec3f(center + r * Vec3f(static_cast<float>(std::sin(th) * std::cos(ph)),
                                    static_cast<float>(std::sin(th) * std::sin(ph)), static_cast<float>(std::cos(th))));
  };
  for (int i = 0; i < stacks; ++i) {
    for (int j = 0; j < slices; ++j) {
      const Vec3f a = P(i, j), b = P(i + 1, j), cc = P(i + 1, j + 1), d = P(i, j + 1);
      if (i > 0) m.addTriangle(a, b, d, c, 0);
      if (i + 1 < stacks) m.addTriangle(b, cc, d, c, 0);
    }
  }
  return m;
}

Mesh makePlane(float z, float h, Rgb8 c) {
  Mesh m;
  m.addQuad({-h, -h, z}, {h, -h, z}, {h, h, z}, {-h, h, z}, c, 0);
  return m;
}

Scene makeBoxRoom(const BoxRoomConfig& cfg) {
  Scene s;
  s.name = "box_room";
  const Vec3f S = cfg.size_m;
  auto P = [&](int x, int y, int z) { return Vec3f(x ? S.x() : 0.f, y ? S.y() : 0.f, z ? S.z() : 0.f); };
  Mesh q;
  auto part = [&](const Vec3f& a, const Vec3f& b, const Vec3f& c, const Vec3f& d, Rgb8 col, const char* cls) {
    Mesh m;
    m.addQuad(a, b, c, d, col, 0);
    s.addLabelledMesh(m, cls, true, cls);
  };
  // Inward-facing: the floor faces +z, the ceiling -z, each wall towards the centre.
  part(P(0, 0, 0), P(1, 0, 0), P(1, 1, 0), P(0, 1, 0), {180, 160, 140}, "floor");
  part(P(0, 0, 1), P(0, 1, 1), P(1, 1, 1), P(1, 0, 1), {240, 240, 240}, "ceiling");
  part(P(0, 0, 0), P(0, 0, 1), P(1, 0, 1), P(1, 0, 0), {200, 90, 90}, "wall");   // y = 0
  part(P(0, 1, 0), P(1, 1, 0), P(1, 1, 1), P(0, 1, 1), {90, 200, 90}, "wall");   // y = Sy
  part(P(0, 0, 0), P(0, 1, 0), P(0, 1, 1), P(0, 0, 1), {90, 90, 200}, "wall");   // x = 0
  part(P(1, 0, 0), P(1, 0, 1), P(1, 1, 1), P(1, 1, 0), {200, 200, 90}, "wall");  // x = Sx
  if (cfg.with_object) {
    s.addLabelledMesh(makeCube(cfg.object_min_m, cfg.object_size_m, {160, 60, 160}), "box", false, "box");
  }
  s.bounds_W.min = Vec3f::Zero();
  s.bounds_W.max = S;
  RoomInfo r;
  r.name = "room";
  r.polygon_W = {{0, 0}, {S.x(), 0}, {S.x(), S.y()}, {0, S.y()}};
  r.ceiling_z_m = S.z();
  s.rooms.push_back(r);
  s.start_T_W_C = defaultStartPose(s);
  s.source = "analytic box room";
  s.licence = "generated";
  return s;
}

}  // namespace occamview
