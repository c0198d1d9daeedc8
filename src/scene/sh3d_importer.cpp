// Sweet Home 3D → Scene: walls (sh3d.md §4), rooms (§5) and pieces (§3, §6, §7) assembled into
// one scene, or one room cut out of its home and closed.

#include "occamview/scene/sh3d_importer.h"

#include <algorithm>
#include <cmath>

#include "occamview/core/error.h"
#include "sh3d_geometry.h"

namespace occamview {
namespace {

using namespace sh3d;

std::string dirOf(const std::string& path) {
  const auto p = path.rfind('/');
  return p == std::string::npos ? std::string() : path.substr(0, p + 1);
}

NamedPose cameraPose(const Camera& c) {
  const Vec3f eye = planToWorld(c.x, c.y, c.z);
  const Vec3f fwd(static_cast<float>(-std::sin(c.yaw) * std::cos(c.pitch)),
                  static_cast<float>(-std::cos(c.yaw) * std::cos(c.pitch)), static_cast<float>(-std::sin(c.pitch)));
  NamedPose np;
  np.name = c.name.empty() ? c.attribute : c.name;
  np.T_W_C = lookAt(eye, fwd);
  np.hfov_rad = c.field_of_view;
  return np;
}

// The room an import cuts out of its home, with its outline in plan cm; no room when the whole
// home is imported.
struct RoomCut {
  const Room* room = nullptr;
  poly2d::Polygon outline;

  // Every wall without a cut; with one, a wall of the room's level that comes within half its
  // thickness + 2 cm of the outline somewhere along it (sampled every 5 cm).
  bool keepsWall(const Wall& w) const {
    if (!room || w.level != room->level) return !room;
    const Vec2d s(w.x_start, w.y_start), e(w.x_end, w.y_end);
    const double len = (e - s).norm();
    const int n = std::max(2, static_cast<int>(len / 5.0) + 1);
    for (int i = 0; i <= n; ++i) {
      const Vec2d q = s + (e - s) * (static_cast<double>(i) / n);
      double d = 1e300;
      for (std::size_t k = 0; k < outline.size(); ++k) {
        d = std::min(d, poly2d::segmentDistance(q, outline[k], outline[(k + 1) % outline.size()]));
      }
      if (d <= w.thickness / 2 + 2.0) return true;
    }
    return false;
  }
};

// The cut that `selector` names (none when empty); the scene is renamed "<home>_<room>[k]".
RoomCut roomCut(const Home& home, const std::string& selector, std::string& scene_name) {
  RoomCut cut;
  if (selector.empty()) return cut;
  int k = 1;
  std::string want;
  cut.room = &findSh3dRoom(home, selector, &want, &k);
  for (const auto& p : cut.room->points) cut.outline.emplace_back(p[0], p[1]);
  cut.outline = poly2d::cleaned(cut.outline, 1e-6);
  scene_name += "_" + want;
  for (auto& ch : scene_name) {
    if (ch == ' ' || ch == '#') ch = '_';
  }
  if (k > 1) scene_name += std::to_string(k);
  return cut;
}

bool pieceShown(const Home& home, const Piece& p) { return p.visible && home.levelViewable(p.level); }

// Openings: every shown door or window on a viewable level.
std::vector<Opening> openingsOf(const Home& home) {
  std::vector<Opening> openings;
  for (const auto& p : home.pieces) {
    if (p.kind != PieceKind::kDoorOrWindow || !pieceShown(home, p)) continue;
    const double ge = home.levelElevation(p.level) + p.elevation;
    openings.push_back({&p, ge, ge + p.height});
  }
  return openings;
}

RoomInfo roomInfo(const Home& home, const Room& r) {
  RoomInfo ri;
  ri.name = r.name;
  const Level* lvl = r.level.empty() ? nullptr : home.findLevel(r.level);
  ri.floor_z_m = static_cast<float>((lvl ? lvl->elevation : 0.0) / 100.0);
  ri.ceiling_z_m = static_cast<float>(((lvl ? lvl->elevation + lvl->height : home.wall_height)) / 100.0);
  for (const auto& p : r.points) ri.polygon_W.emplace_back(static_cast<float>(p[0] / 100), static_cast<float>(-p[1] / 100));
  return ri;
}

// Bounds: the building (walls, floors, ceilings), raised to any structural piece (roofs) standing
// over it; the garden and furniture outside do not count.
Aabb sceneBounds(const Scene& scene, const Aabb& building) {
  Aabb bounds = building;
  for (const auto& o : scene.objects) {
    if (!o.structural || o.aabb_W.empty()) continue;
    const Vec3f c = o.aabb_W.center();
    if (c.x() >= building.min.x() && c.x() <= building.max.x() && c.y() >= building.min.y() && c.y() <= building.max.y()) {
      bounds.max.z() = std::max(bounds.max.z(), o.aabb_W.max.z());
    }
  }
  return bounds;
}

// The home's stored and observer cameras; the start pose is the first stored camera inside the
// bounds (a whole home only), else the default.
void addCameras(const Home& home, bool whole_home, Scene& scene) {
  for (const auto& c : home.cameras) {
    if (c.attribute == "storedCamera" || c.attribute == "observerCamera") scene.cameras.push_back(cameraPose(c));
  }
  scene.start_T_W_C = defaultStartPose(scene);
  if (!whole_home) return;
  for (const auto& c : home.cameras) {
    if (c.attribute != "storedCamera") continue;
    const NamedPose np = cameraPose(c);
    if (scene.bounds_W.contains(np.T_W_C.translation())) {
      scene.start_T_W_C = np.T_W_C;
      break;
    }
  }
}

}  // namespace

Scene Sh3dLibrary::importHome(const std::string& name, const Sh3dImportOptions& options) const {
  return importHome(loadHome(name), "sweethome3d 7.0.2 (Debian): " + name + ".xml", options);
}

Scene Sh3dLibrary::importHome(const Home& home, const std::string& source, const Sh3dImportOptions& options) const {
  Scene scene;
  scene.name = home.name;
  if (scene.name.ends_with(".sh3d")) scene.name.resize(scene.name.size() - 5);
  scene.source = source;
  scene.licence = home.licence.empty() ? "CC-BY 3.0 / GPL (Sweet Home 3D examples)" : home.licence;
  const RoomCut cut = roomCut(home, options.room, scene.name);

  // Openings and staircase holes join the rooms and levels of a whole home; a cut room stays
  // closed (none).
  const std::vector<Opening> openings = cut.room ? std::vector<Opening>{} : openingsOf(home);
  const std::vector<StairHole> holes = cut.room ? std::vector<StairHole>{} : stairHoles(home, *this);
  Aabb building;
  std::vector<const Wall*> walls_used;
  for (const auto& w : home.walls) {
    if (!home.levelViewable(w.level) || !cut.keepsWall(w)) continue;
    Mesh m = buildWallMesh(home, w, openings);
    if (m.numTriangles() == 0) continue;
    building.extend(m.bounds());
    scene.addLabelledMesh(std::move(m), "wall", true, w.id);
    walls_used.push_back(&w);
  }
  for (const auto& r : home.rooms) {
    if (!home.levelViewable(r.level) || (cut.room && &r != cut.room)) continue;
    const std::size_t before = scene.objects.size();
    addRoomMeshes(home, r, scene, r.name, holes);
    for (std::size_t i = before; i < scene.objects.size(); ++i) building.extend(scene.objects[i].aabb_W);
    scene.rooms.push_back(roomInfo(home, r));
  }
  if (cut.room) {
    // Close the room: where its outline has no wall beside it, add a synthetic wall strip.
    Mesh closure = closureWalls(home, *cut.room, cut.outline, walls_used, options.closure_wall_thickness_m);
    if (closure.numTriangles() > 0) {
      building.extend(closure.bounds());
      scene.addLabelledMesh(std::move(closure), "wall", true, "closure");
    }
  }

  for (const auto& p : home.pieces) {
    if (!pieceShown(home, p)) continue;
    if (cut.room) {
      if (p.kind == PieceKind::kDoorOrWindow) continue;  // openings are closed in a cut room
      if (p.level != cut.room->level || !poly2d::contains(cut.outline, Vec2d(p.x, p.y))) continue;
    } else if (pieceIsDoor(p) && !idSuffix(p.catalog_id).ends_with("Frame") && !options.keep_door_models) {
      continue;
    }
    const ObjModel& m = model(p.model);
    PieceMeshInput in{&p, &m, &builtin_materials_, {}, home.levelElevation(p.level)};
    for (const auto& lib : m.mtllibs) in.libs.push_back(&mtllib(dirOf(p.model) + lib));
    Mesh mesh = buildPieceMesh(in);
    mesh.validate(jarPath() + "!" + p.model);
    scene.addLabelledMesh(std::move(mesh), pieceClass(p), pieceStructural(p), p.name + " [" + p.catalog_id + "]");
  }

  if (building.empty()) throw FormatError(source + ": the home has no walls or rooms to import");
  scene.bounds_W = sceneBounds(scene, building);
  addCameras(home, !cut.room, scene);
  scene.validate(source);
  return scene;
}

}  // namespace occamview
