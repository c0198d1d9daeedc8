// Sweet Home 3D rooms → meshes: floors, ceilings and slabs with staircase holes (sh3d.md §5),
// room selectors, and the synthetic walls that close a room cut out of its home.

#include <algorithm>
#include <cmath>
#include <map>

#include "occamview/core/error.h"
#include "occamview/scene/sh3d_importer.h"
#include "sh3d_geometry.h"

namespace occamview {

std::vector<std::string> sh3dRoomSelectors(const sh3d::Home& home) {
  std::vector<std::string> out;
  std::map<std::string, int> seen;
  for (const auto& r : home.rooms) {
    const std::string name = r.name.empty() ? std::string(kUnnamedRoom) : r.name;
    const int k = ++seen[name];
    out.push_back(k == 1 ? name : name + "#" + std::to_string(k));
  }
  return out;
}

const sh3d::Room& findSh3dRoom(const sh3d::Home& home, const std::string& selector, std::string* name, int* index) {
  std::string want = selector;
  int k = 1;
  // An exact room name wins ("Bedroom #2" is a name in some homes); otherwise "Name#k" is the
  // k-th room called Name; "(unnamed)" stands for a room without a name.
  const auto named = [&](const sh3d::Room& r, const std::string& n) {
    return r.name == n || (r.name.empty() && n == kUnnamedRoom);
  };
  const bool exact = std::any_of(home.rooms.begin(), home.rooms.end(), [&](const sh3d::Room& r) { return named(r, want); });
  if (const auto h = want.rfind('#'); !exact && h != std::string::npos && h + 1 < want.size() && h + 1 + 6 > want.size() &&
                                      std::all_of(want.begin() + static_cast<long>(h) + 1, want.end(), ::isdigit)) {
    k = std::stoi(want.substr(h + 1));
    want = want.substr(0, h);
  }
  int seen = 0;
  for (const auto& r : home.rooms) {
    if (named(r, want) && ++seen == k) {
      if (name) *name = want;
      if (index) *index = k;
      return r;
    }
  }
  std::string names;
  for (const auto& n : sh3dRoomSelectors(home)) names += (names.empty() ? "" : ", ") + n;
  throw NotFoundError("home '" + home.name + "' has no room '" + selector + "' (rooms: " + names + ")");
}

namespace sh3d {
namespace {

Vec3f at(const Vec2d& w, double z) { return planToWorld(w.x(), -w.y(), z); }

bool holeCrosses(const StairHole& h, double z) { return h.bottom < z - 1e-6 && z <= h.top + 1e-6; }

// A room's outline in plan cm and in world xy (plan y flips, so its triangles come out
// counter-clockwise seen from +z), its triangulation and its level.
struct RoomOutline {
  poly2d::Polygon plan, world;
  std::vector<std::array<std::uint32_t, 3>> tris;
  const Level* level = nullptr;
  double elevation = 0;
  bool lowest = true, last = true;

  // The surface as convex pieces in world xy, each with the triangle it came from (`src`), minus
  // the holes crossing height z.
  std::vector<poly2d::Polygon> surface(double z, const std::vector<StairHole>& holes, std::vector<std::size_t>& src) const {
    std::vector<poly2d::Polygon> pieces;
    src.clear();
    for (std::size_t k = 0; k < tris.size(); ++k) {
      pieces.push_back({world[tris[k][0]], world[tris[k][1]], world[tris[k][2]]});
      src.push_back(k);
    }
    for (const auto& h : holes)
      if (holeCrosses(h, z)) pieces = poly2d::subtract(pieces, h.outline, &src, 1e-6);
    return pieces;
  }
};

// The floor (facing up) and, above the lowest level, the slab under it with its edges.
Mesh floorMesh(const RoomOutline& r, Rgb8 c, const std::vector<StairHole>& holes) {
  Mesh m;
  const double elev = r.elevation;
  std::vector<std::size_t> src;
  const auto pieces = r.surface(elev, holes, src);
  for (const auto& p : pieces)
    for (std::size_t i = 1; i + 1 < p.size(); ++i) m.addTriangle(at(p[0], elev), at(p[i], elev), at(p[i + 1], elev), c, 0);
  if (r.lowest) return m;
  // The slab bottom lies in the plane of the ceiling below; lift it by 1 mm so the lower room's
  // ceiling colour shows from below instead of z-fighting with it.
  const double bot = elev - r.level->floor_thickness + 0.1;
  for (const auto& p : pieces)  // slab bottom faces down: reversed order
    for (std::size_t i = 1; i + 1 < p.size(); ++i) m.addTriangle(at(p[0], bot), at(p[i + 1], bot), at(p[i], bot), c, 0);
  const auto& poly = r.plan;
  for (std::size_t i = 0; i < poly.size(); ++i) {
    const Vec2d& a = poly[i];
    const Vec2d& b = poly[(i + 1) % poly.size()];
    m.addQuad(planToWorld(a.x(), a.y(), bot), planToWorld(b.x(), b.y(), bot), planToWorld(b.x(), b.y(), elev),
              planToWorld(a.x(), a.y(), elev), c, 0);
  }
  // The slab's edge around each hole, where the hole's side lies over this room.
  for (const auto& h : holes) {
    if (!holeCrosses(h, elev)) continue;
    for (std::size_t i = 0; i < h.outline.size(); ++i) {
      const Vec2d& a = h.outline[i];
      const Vec2d& b = h.outline[(i + 1) % h.outline.size()];
      if (!poly2d::contains(r.world, 0.5 * (a + b))) continue;
      m.addQuad(at(a, bot), at(b, bot), at(b, elev), at(a, elev), c, 0);
    }
  }
  return m;
}

// The ceiling height at each outline vertex: the level's height, or under the top level the top
// of the wall of that level nearest to the vertex (§5).
std::vector<double> ceilingHeights(const Home& home, const Room& room, const RoomOutline& r) {
  const auto& poly = r.plan;
  std::vector<double> z(poly.size(), r.elevation + (r.level ? r.level->height : home.wall_height));
  if (!r.last) return z;
  for (std::size_t i = 0; i < poly.size(); ++i) {
    double best = 1e300;
    double top = home.wall_height + r.elevation;
    for (const auto& w : home.walls) {
      if (w.level != room.level) continue;
      const Vec2d s(w.x_start, w.y_start), e(w.x_end, w.y_end);
      const double d = poly2d::segmentDistance(poly[i], s, e);
      if (d < best) {
        best = d;
        const WallSpan sp = wallSpan(home, w);
        const double len = (e - s).norm();
        const double t = len > 0 ? std::clamp((poly[i] - s).dot(e - s) / (len * len), 0.0, 1.0) : 0.0;
        top = sp.top_start + t * (sp.top_end - sp.top_start);
      }
    }
    z[i] = top;
  }
  return z;
}

// The ceiling (facing down), each point at the height interpolated in its source triangle.
Mesh ceilingMesh(const Home& home, const Room& room, const RoomOutline& r, Rgb8 c, const std::vector<StairHole>& holes) {
  Mesh m;
  const std::vector<double> z = ceilingHeights(home, room, r);
  const auto& wpoly = r.world;
  const auto& tris = r.tris;
  // Height at a point of source triangle k: barycentric in that triangle's corner heights.
  auto zAt = [&](const Vec2d& q, std::size_t k) {
    const Vec2d &a = wpoly[tris[k][0]], &b = wpoly[tris[k][1]], &cc = wpoly[tris[k][2]];
    const double d = (b - a).x() * (cc - a).y() - (b - a).y() * (cc - a).x();
    if (std::abs(d) < 1e-12) return z[tris[k][0]];
    const double u = ((q - a).x() * (cc - a).y() - (q - a).y() * (cc - a).x()) / d;
    const double v = ((b - a).x() * (q - a).y() - (b - a).y() * (q - a).x()) / d;
    return (1 - u - v) * z[tris[k][0]] + u * z[tris[k][1]] + v * z[tris[k][2]];
  };
  // A hole cuts the ceiling where the staircase reaches it; the ceiling's lowest corner decides.
  std::vector<std::size_t> src;
  const auto pieces = r.surface(*std::min_element(z.begin(), z.end()), holes, src);
  for (std::size_t j = 0; j < pieces.size(); ++j) {  // facing down: reversed order
    const auto& p = pieces[j];
    for (std::size_t i = 1; i + 1 < p.size(); ++i) {
      m.addTriangle(at(p[0], zAt(p[0], src[j])), at(p[i + 1], zAt(p[i + 1], src[j])), at(p[i], zAt(p[i], src[j])), c, 0);
    }
  }
  return m;
}

}  // namespace

void addRoomMeshes(const Home& home, const Room& room, Scene& scene, const std::string& label,
                   const std::vector<StairHole>& holes) {
  RoomOutline r;
  for (const auto& pt : room.points) r.plan.emplace_back(pt[0], pt[1]);
  r.plan = poly2d::cleaned(r.plan, 1e-6);
  if (r.plan.size() < 3) return;
  r.level = room.level.empty() ? nullptr : home.findLevel(room.level);
  r.elevation = r.level ? r.level->elevation : 0.0;
  r.lowest = !r.level || r.level == &home.levels.front();
  r.last = !r.level || r.level == &home.levels.back();
  for (const auto& q : r.plan) r.world.emplace_back(q.x(), -q.y());
  r.tris = poly2d::triangulate(r.world);
  const Rgb8 white{255, 255, 255};
  if (room.floor_visible) {
    const Rgb8 c = room.floor_color ? colorFromArgb(*room.floor_color) : white;
    scene.addLabelledMesh(floorMesh(r, c, holes), "floor", true, label);
  }
  if (room.ceiling_visible) {
    const Rgb8 c = room.ceiling_color ? colorFromArgb(*room.ceiling_color) : white;
    scene.addLabelledMesh(ceilingMesh(home, room, r, c, holes), "ceiling", true, label);
  }
}

std::vector<StairHole> stairHoles(const Home& home, const Sh3dLibrary& lib) {
  std::vector<StairHole> out;
  for (const auto& p : home.pieces) {
    std::string shape = p.staircase_cut_out;
    if (shape.empty()) {
      if (const auto* c = lib.catalog(p.catalog_id)) shape = c->staircase_cut_out;
    }
    if (shape.empty() || !p.visible || !home.levelViewable(p.level)) continue;
    const poly2d::Polygon unit = poly2d::parseSvgPolyline(shape).value_or(poly2d::Polygon{{0, 0}, {1, 0}, {1, 1}, {0, 1}});
    const double w = p.width_in_plan.value_or(p.width), d = p.depth_in_plan.value_or(p.depth);
    const double c = std::cos(p.angle), s = std::sin(p.angle);
    StairHole h;
    for (const auto& q : unit) {
      const double u = p.model_mirrored ? 1.0 - q.x() : q.x();
      const double lx = (u - 0.5) * w, ly = (q.y() - 0.5) * d;
      h.outline.emplace_back(p.x + lx * c - ly * s, -(p.y + lx * s + ly * c));  // plan → world xy
    }
    if (poly2d::signedArea(h.outline) < 0) h.outline = poly2d::Polygon(h.outline.rbegin(), h.outline.rend());
    h.bottom = home.levelElevation(p.level) + p.elevation;
    h.top = h.bottom + p.height;
    out.push_back(std::move(h));
  }
  return out;
}

Mesh closureWalls(const Home& home, const Room& cut, const poly2d::Polygon& cut_poly, const std::vector<const Wall*>& walls,
                  double thickness_m) {
  std::vector<std::vector<std::array<Vec2d, 4>>> quads;
  for (const Wall* w : walls) quads.push_back(wallQuads(home, *w));
  const double t_cm = thickness_m * 100.0;
  const double area_sign = poly2d::signedArea(cut_poly) > 0 ? 1.0 : -1.0;
  const Level* lvl = cut.level.empty() ? nullptr : home.findLevel(cut.level);
  const double elev = lvl ? lvl->elevation : 0.0;
  const double top = elev + (lvl ? lvl->height : home.wall_height);
  Mesh closure;
  const Rgb8 white{240, 240, 240};
  for (std::size_t k = 0; k < cut_poly.size(); ++k) {
    const Vec2d a = cut_poly[k], b = cut_poly[(k + 1) % cut_poly.size()];
    const double len = (b - a).norm();
    if (len < 1e-6) continue;
    const Vec2d dir = (b - a) / len;
    // Outward normal in plan coordinates: for a counter-clockwise (in plan axes) polygon the
    // outside is on the right of the edge direction, i.e. (dir.y, -dir.x).
    const Vec2d out = area_sign * Vec2d(dir.y(), -dir.x());
    const int n = std::max(1, static_cast<int>(std::ceil(len / 5.0)));
    std::vector<char> open(n, 0);
    for (int i = 0; i < n; ++i) {
      const Vec2d q = a + dir * ((i + 0.5) * len / n) + out * 2.0;
      bool covered = false;
      for (const auto& wq : quads) {
        for (const auto& qd : wq) {
          if (poly2d::contains({qd[0], qd[1], qd[2], qd[3]}, q)) covered = true;
        }
      }
      open[i] = !covered;
    }
    for (int i = 0; i < n;) {
      if (!open[i]) {
        ++i;
        continue;
      }
      int j = i;
      while (j < n && open[j]) ++j;
      const Vec2d p0 = a + dir * (i * len / n), p1 = a + dir * (j * len / n);
      const Vec2d q0 = p0 + out * t_cm, q1 = p1 + out * t_cm;
      const Vec3f A0 = planToWorld(p0.x(), p0.y(), elev), A1 = planToWorld(p1.x(), p1.y(), elev);
      const Vec3f B0 = planToWorld(q0.x(), q0.y(), elev), B1 = planToWorld(q1.x(), q1.y(), elev);
      const Vec3f up(0, 0, static_cast<float>((top - elev) / 100.0));
      closure.addQuad(A0, A1, A1 + up, A0 + up, white, 0);
      closure.addQuad(B1, B0, B0 + up, B1 + up, white, 0);
      closure.addQuad(A0 + up, A1 + up, B1 + up, B0 + up, white, 0);
      closure.addQuad(A1, B1, B1 + up, A1 + up, white, 0);
      closure.addQuad(B0, A0, A0 + up, B0 + up, white, 0);
      i = j;
    }
  }
  return closure;
}

}  // namespace sh3d
}  // namespace occamview
