// Sweet Home 3D → Scene: pieces (sh3d.md §3, §6, §7), rooms (§5), assembly, single-room cuts.

#include "occamview/scene/sh3d_importer.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <numbers>
#include <set>
#include <sstream>

#include "occamview/core/error.h"
#include "sh3d_geometry.h"

#ifndef OCCAMVIEW_DATA_DIR
#define OCCAMVIEW_DATA_DIR ".data"
#endif

namespace occamview {
namespace {

constexpr const char* kExamplesDir = "com/eteks/sweethome3d/io/resources/examples/";
constexpr const char* kCatalogEntry = "com/eteks/sweethome3d/io/DefaultFurnitureCatalog.properties";
constexpr const char* kObjLoaderClass = "com/eteks/sweethome3d/j3d/OBJLoader.class";

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return std::tolower(c); });
  return s;
}

std::string unescapeProperty(const std::string& v) {
  std::string out;
  for (std::size_t i = 0; i < v.size(); ++i) {
    if (v[i] == '\\' && i + 1 < v.size()) {
      const char c = v[++i];
      if (c == 'u' && i + 4 < v.size() + 0) {
        const unsigned code = static_cast<unsigned>(std::stoul(v.substr(i + 1, 4), nullptr, 16));
        i += 4;
        if (code < 0x80) {
          out.push_back(static_cast<char>(code));
        } else if (code < 0x800) {
          out.push_back(static_cast<char>(0xC0 | (code >> 6)));
          out.push_back(static_cast<char>(0x80 | (code & 0x3F)));
        } else {
          out.push_back(static_cast<char>(0xE0 | (code >> 12)));
          out.push_back(static_cast<char>(0x80 | ((code >> 6) & 0x3F)));
          out.push_back(static_cast<char>(0x80 | (code & 0x3F)));
        }
      } else if (c == 'n') {
        out.push_back('\n');
      } else if (c == 't') {
        out.push_back('\t');
      } else {
        out.push_back(c);
      }
    } else {
      out.push_back(v[i]);
    }
  }
  return out;
}

// SH3D converts Kd to 8-bit colours by truncation (sh3d.md §6).
Rgb8 kdToRgb(const Vec3f& kd) {
  Rgb8 c;
  for (int i = 0; i < 3; ++i) {
    c[i] = static_cast<std::uint8_t>(std::clamp(static_cast<int>(kd[i] * 255.f), 0, 255));
  }
  return c;
}

std::string dirOf(const std::string& path) {
  const auto p = path.rfind('/');
  return p == std::string::npos ? std::string() : path.substr(0, p + 1);
}

// COCO-compatible classes of SH3D catalogue ids (sh3d.md §7).
const std::map<std::string, std::string>& cocoMap() {
  static const std::map<std::string, std::string> m = {{"chair", "chair"},
                                                       {"armchair", "chair"},
                                                       {"stool", "chair"},
                                                       {"sofa", "couch"},
                                                       {"cornerSofa", "couch"},
                                                       {"bed", "bed"},
                                                       {"bed140x190", "bed"},
                                                       {"bed90x190", "bed"},
                                                       {"bunkBed90x190", "bed"},
                                                       {"cornerBunkBed90x190", "bed"},
                                                       {"loftBed140x190", "bed"},
                                                       {"squareTable", "dining table"},
                                                       {"roundTable", "dining table"},
                                                       {"toiletUnit", "toilet"},
                                                       {"sink", "sink"},
                                                       {"washbasin", "sink"},
                                                       {"washbasinWithCabinet", "sink"},
                                                       {"fridgeFreezer", "refrigerator"},
                                                       {"cooker", "oven"},
                                                       {"flatTV", "tv"},
                                                       {"plant", "potted plant"},
                                                       {"flowers", "vase"}};
  return m;
}

// Natural names where splitting the camel-case id does not give one (docs/scenes.md, "Classes").
// None may contain a structural word (isStructuralClass: "wall", "door", …).
const std::map<std::string, std::string>& naturalNames() {
  static const std::map<std::string, std::string> m = {{"clothesWasher", "washing machine"},
                                                       {"electricRadiator", "radiator"},
                                                       {"hotWaterRadiator", "radiator"},
                                                       {"fittedBath", "bath"},
                                                       {"workLamp", "desk lamp"},
                                                       {"kitchenUpperCabinet", "kitchen upper cabinet"},
                                                       {"tvUnit", "tv stand"}};
  return m;
}

bool isTexturablePrimitive(const std::string& id) {
  return id == "eTeks#texturableBox" || id == "eTeks#texturableCylinder" || id == "eTeks#texturableTriangle";
}

std::string idSuffix(const std::string& id) {
  const auto p = id.find('#');
  return p == std::string::npos ? id : id.substr(p + 1);
}

}  // namespace

std::string sh3dClassName(const std::string& catalog_id, const std::string& piece_name) {
  const std::string suffix = idSuffix(catalog_id);
  if (const auto it = cocoMap().find(suffix); it != cocoMap().end()) return it->second;
  if (const auto it = naturalNames().find(suffix); it != naturalNames().end()) return it->second;
  // Generic: "kitchenCabinet" → "kitchen cabinet", "bed140x190" → "bed", "shelf_2" → "shelf";
  // a piece without an id takes its name, the same way.
  const std::string& text = suffix.empty() ? piece_name : suffix;
  std::string words;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const unsigned char ch = static_cast<unsigned char>(text[i]);
    if (std::isalpha(ch)) {
      const bool boundary = std::isupper(ch) && i > 0 && std::islower(static_cast<unsigned char>(text[i - 1]));
      if (boundary && !words.empty() && words.back() != ' ') words += ' ';
      words += static_cast<char>(std::tolower(ch));
    } else if (!words.empty() && words.back() != ' ') {
      words += ' ';  // digits, punctuation and spaces separate words and are dropped
    }
  }
  // Drop one-letter leftovers of dimensions ("140x190" leaves "x").
  std::string out;
  std::stringstream ss(words);
  for (std::string w; ss >> w;)
    if (w.size() > 1) out += (out.empty() ? "" : " ") + w;
  return out.empty() ? "object" : out;
}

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

Sh3dLibrary::Sh3dLibrary(const std::string& jar_path)
    : zip_([&] {
        if (!std::filesystem::exists(jar_path)) {
          throw IoError("Sweet Home 3D jar not found at " + jar_path +
                        " (run scripts/setup, or set OCCAMVIEW_SH3D_JAR to sweethome3d.jar of the "
                        "Debian package sweethome3d)");
        }
        return jar_path;
      }()) {
  // The built-in material table: one CONSTANT_Utf8 of OBJLoader.class beginning "newmtl amber".
  const auto consts = javaClassUtf8Constants(zip_.read(kObjLoaderClass), jar_path + "!" + kObjLoaderClass);
  for (const auto& s : consts) {
    if (s.starts_with("newmtl ") && s.find("newmtl amber") != std::string::npos && s.size() > 1000) {
      builtin_materials_ = parseMtl(s);
      break;
    }
  }
  if (builtin_materials_.empty()) {
    throw FormatError(jar_path + "!" + kObjLoaderClass + ": built-in material table not found");
  }
  std::istringstream props(zip_.read(kCatalogEntry));
  std::map<std::string, std::map<std::string, std::string>> by_index;
  std::string line;
  while (std::getline(props, line)) {
    if (line.empty() || line[0] == '#' || line[0] == '!') continue;
    const auto eq = line.find('=');
    const auto hash = line.find('#');
    if (eq == std::string::npos || hash == std::string::npos || hash > eq) continue;
    by_index[line.substr(hash + 1, eq - hash - 1)][line.substr(0, hash)] = unescapeProperty(line.substr(eq + 1));
  }
  for (auto& [idx, kv] : by_index) {
    if (!kv.count("id")) continue;
    Sh3dCatalogEntry e;
    e.id = kv["id"];
    e.name = kv["name"];
    e.category = kv["category"];
    e.door_or_window = kv["doorOrWindow"] == "true";
    e.staircase = kv.count("staircaseCutOutShape") > 0;
    if (e.staircase) e.staircase_cut_out = kv["staircaseCutOutShape"];
    catalog_[e.id] = e;
  }
}

Sh3dLibrary::~Sh3dLibrary() = default;

std::string Sh3dLibrary::defaultJarPath() {
  if (const char* env = std::getenv("OCCAMVIEW_SH3D_JAR"); env && *env) return env;
  std::string dir = OCCAMVIEW_DATA_DIR;
  if (const char* env = std::getenv("OCCAMVIEW_DATA_DIR"); env && *env) dir = env;
  return dir + "/sweethome3d/usr/share/sweethome3d/sweethome3d.jar";
}

std::vector<std::string> Sh3dLibrary::homeNames() const {
  std::vector<std::string> out;
  for (const auto& e : zip_.list(kExamplesDir)) {
    if (e.ends_with(".xml"))
      out.push_back(e.substr(std::string(kExamplesDir).size(), e.size() - std::string(kExamplesDir).size() - 4));
  }
  return out;
}

sh3d::Home Sh3dLibrary::loadHome(const std::string& name) const {
  const std::string entry = std::string(kExamplesDir) + name + ".xml";
  if (!zip_.contains(entry)) {
    std::string names;
    for (const auto& n : homeNames()) names += (names.empty() ? "" : ", ") + n;
    throw NotFoundError("unknown Sweet Home 3D home '" + name + "' in " + zip_.path() + " (available: " + names + ")");
  }
  sh3d::Home h = sh3d::parseHomeXml(zip_.read(entry), zip_.path() + "!" + entry);
  if (h.name.empty()) h.name = name;
  return h;
}

const Sh3dCatalogEntry* Sh3dLibrary::catalog(const std::string& id) const {
  const auto it = catalog_.find(id);
  return it == catalog_.end() ? nullptr : &it->second;
}

bool Sh3dLibrary::pieceIsDoor(const sh3d::Piece& p) const {
  if (p.kind != sh3d::PieceKind::kDoorOrWindow) return false;
  // A door by its catalogue id or by the name the author gave it ("Double door" drawn with a
  // French window model stands between two rooms and must open).
  return lower(idSuffix(p.catalog_id)).find("door") != std::string::npos || lower(p.name).find("door") != std::string::npos;
}

bool Sh3dLibrary::pieceStructural(const sh3d::Piece& p) const {
  if (p.kind == sh3d::PieceKind::kDoorOrWindow) return true;
  if (const auto* c = catalog(p.catalog_id); c && (c->door_or_window || c->staircase || c->category == "Staircases")) {
    return true;
  }
  if (std::abs(p.pitch) > 1e-6 || std::abs(p.roll) > 1e-6) return true;  // roofs, slopes
  return isStructuralClass(pieceClass(p));
}

std::string Sh3dLibrary::pieceClass(const sh3d::Piece& p) const {
  const auto* c = catalog(p.catalog_id);
  if (p.kind == sh3d::PieceKind::kDoorOrWindow || (c && c->door_or_window)) {
    return pieceIsDoor(p) ? "door" : "window";
  }
  if ((c && (c->staircase || c->category == "Staircases")) || lower(p.catalog_id).find("staircase") != std::string::npos) {
    return "stairs";
  }
  if (std::abs(p.pitch) > 1e-6 || std::abs(p.roll) > 1e-6) return "roof";
  if (isTexturablePrimitive(p.catalog_id)) return p.name.empty() ? "box" : sh3dClassName("", p.name);
  return sh3dClassName(p.catalog_id, p.name);
}

int Sh3dLibrary::countShownPieces(const sh3d::Home& home) {
  int n = 0;
  for (const auto& p : home.pieces) n += p.visible && home.levelViewable(p.level);
  return n;
}

const ObjModel& Sh3dLibrary::model(const std::string& path) const {
  {
    std::lock_guard<std::mutex> lock(cache_mutex_);
    if (auto it = models_.find(path); it != models_.end()) return *it->second;
  }
  if (!zip_.contains(path)) {
    throw NotFoundError(zip_.path() + ": model '" + path + "' is not in the jar");
  }
  auto m = std::make_unique<ObjModel>(parseObj(zip_.read(path), zip_.path() + "!" + path));
  std::lock_guard<std::mutex> lock(cache_mutex_);
  auto [it, inserted] = models_.emplace(path, std::move(m));
  return *it->second;
}

const MaterialTable& Sh3dLibrary::mtllib(const std::string& path) const {
  {
    std::lock_guard<std::mutex> lock(cache_mutex_);
    if (auto it = mtllibs_.find(path); it != mtllibs_.end()) return *it->second;
  }
  auto t = std::make_unique<MaterialTable>();
  if (zip_.contains(path)) *t = parseMtl(zip_.read(path));
  std::lock_guard<std::mutex> lock(cache_mutex_);
  auto [it, inserted] = mtllibs_.emplace(path, std::move(t));
  return *it->second;
}

namespace {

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
Mat4 pieceTransform(const sh3d::Piece& p, const ObjModel& m, double level_elevation) {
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
      const Eigen::Vector4d c((k & 1) ? 0.5 : -0.5, (k & 2) ? 0.5 : -0.5, (k & 4) ? 0.5 : -0.5, 1.0);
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

namespace {

struct PieceMeshInput {
  const sh3d::Piece* piece;
  const ObjModel* model;
  const MaterialTable* builtin;
  std::vector<const MaterialTable*> libs;
  double level_elevation;
};

Mesh buildPieceMesh(const PieceMeshInput& in) {
  const sh3d::Piece& p = *in.piece;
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
        c = sh3d::colorFromArgb(*mo.color);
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
      c = sh3d::colorFromArgb(*p.color);
    }
    mesh.face_colors.push_back(c);
    mesh.face_instance.push_back(0);
  }
  return mesh;
}

// A staircase's hole (§5): its cut-out outline in world xy (cm, counter-clockwise seen from +z)
// and the heights it spans. It cuts every floor whose level elevation lies in (bottom, top] and
// every ceiling whose height lies in (bottom, top].
struct StairHole {
  poly2d::Polygon outline;
  double bottom = 0, top = 0;
};

// Floor (facing up), ceiling (facing down) and, above the lowest level, the slab under the floor,
// with the holes of the staircases that cross them.
void addRoomMeshes(const sh3d::Home& home, const sh3d::Room& room, Scene& scene, const std::string& label,
                   const std::vector<StairHole>& holes) {
  using namespace sh3d;
  poly2d::Polygon poly;
  for (const auto& pt : room.points) poly.emplace_back(pt[0], pt[1]);
  poly = poly2d::cleaned(poly, 1e-6);
  if (poly.size() < 3) return;
  const Level* lvl = room.level.empty() ? nullptr : home.findLevel(room.level);
  const double elev = lvl ? lvl->elevation : 0.0;
  const bool lowest = !lvl || lvl == &home.levels.front();
  const bool last = !lvl || lvl == &home.levels.back();
  // Triangulate in world xy (plan y flips), so triangles come out counter-clockwise seen from +z.
  poly2d::Polygon wpoly;
  for (const auto& q : poly) wpoly.emplace_back(q.x(), -q.y());
  const auto tris = poly2d::triangulate(wpoly);
  // The room's surface as convex pieces in world xy, each with the triangle it came from, minus
  // the holes crossing height z.
  auto surface = [&](double z, std::vector<std::size_t>& src) {
    std::vector<poly2d::Polygon> pieces;
    src.clear();
    for (std::size_t k = 0; k < tris.size(); ++k) {
      pieces.push_back({wpoly[tris[k][0]], wpoly[tris[k][1]], wpoly[tris[k][2]]});
      src.push_back(k);
    }
    for (const auto& h : holes)
      if (h.bottom < z - 1e-6 && z <= h.top + 1e-6) pieces = poly2d::subtract(pieces, h.outline, &src, 1e-6);
    return pieces;
  };
  auto at = [](const Vec2d& w, double z) { return planToWorld(w.x(), -w.y(), z); };
  const Rgb8 white{255, 255, 255};
  if (room.floor_visible) {
    Mesh m;
    const Rgb8 c = room.floor_color ? colorFromArgb(*room.floor_color) : white;
    std::vector<std::size_t> src;
    const auto pieces = surface(elev, src);
    for (const auto& p : pieces)
      for (std::size_t i = 1; i + 1 < p.size(); ++i) m.addTriangle(at(p[0], elev), at(p[i], elev), at(p[i + 1], elev), c, 0);
    if (!lowest) {
      // The slab bottom lies in the plane of the ceiling below; lift it by 1 mm so the lower
      // room's ceiling colour shows from below instead of z-fighting with it.
      const double bot = elev - lvl->floor_thickness + 0.1;
      for (const auto& p : pieces)  // slab bottom faces down: reversed order
        for (std::size_t i = 1; i + 1 < p.size(); ++i) m.addTriangle(at(p[0], bot), at(p[i + 1], bot), at(p[i], bot), c, 0);
      for (std::size_t i = 0; i < poly.size(); ++i) {
        const Vec2d& a = poly[i];
        const Vec2d& b = poly[(i + 1) % poly.size()];
        m.addQuad(planToWorld(a.x(), a.y(), bot), planToWorld(b.x(), b.y(), bot), planToWorld(b.x(), b.y(), elev),
                  planToWorld(a.x(), a.y(), elev), c, 0);
      }
      // The slab's edge around each hole, where the hole's side lies over this room.
      for (const auto& h : holes) {
        if (!(h.bottom < elev - 1e-6 && elev <= h.top + 1e-6)) continue;
        for (std::size_t i = 0; i < h.outline.size(); ++i) {
          const Vec2d& a = h.outline[i];
          const Vec2d& b = h.outline[(i + 1) % h.outline.size()];
          if (!poly2d::contains(wpoly, 0.5 * (a + b))) continue;
          m.addQuad(at(a, bot), at(b, bot), at(b, elev), at(a, elev), c, 0);
        }
      }
    }
    scene.addLabelledMesh(std::move(m), "floor", true, label);
  }
  if (room.ceiling_visible) {
    Mesh m;
    const Rgb8 c = room.ceiling_color ? colorFromArgb(*room.ceiling_color) : white;
    std::vector<double> z(poly.size(), elev + (lvl ? lvl->height : home.wall_height));
    if (last) {
      // Each ceiling vertex takes the top of the nearest wall of its level (§5).
      for (std::size_t i = 0; i < poly.size(); ++i) {
        double best = 1e300;
        double top = home.wall_height + elev;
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
    }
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
    const auto pieces = surface(*std::min_element(z.begin(), z.end()), src);
    for (std::size_t j = 0; j < pieces.size(); ++j) {  // facing down: reversed order
      const auto& p = pieces[j];
      for (std::size_t i = 1; i + 1 < p.size(); ++i) {
        m.addTriangle(at(p[0], zAt(p[0], src[j])), at(p[i + 1], zAt(p[i + 1], src[j])), at(p[i], zAt(p[i], src[j])), c, 0);
      }
    }
    scene.addLabelledMesh(std::move(m), "ceiling", true, label);
  }
}

// The holes of every shown staircase: the piece's staircaseCutOutShape (or its catalogue
// entry's), an outline of straight segments in the unit square of the footprint; a shape with
// arcs is cut as the footprint's rectangle.
std::vector<StairHole> stairHoles(const sh3d::Home& home, const Sh3dLibrary& lib) {
  using namespace sh3d;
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

NamedPose cameraPose(const sh3d::Camera& c) {
  const Vec3f eye = sh3d::planToWorld(c.x, c.y, c.z);
  const Vec3f fwd(static_cast<float>(-std::sin(c.yaw) * std::cos(c.pitch)),
                  static_cast<float>(-std::cos(c.yaw) * std::cos(c.pitch)), static_cast<float>(-std::sin(c.pitch)));
  NamedPose np;
  np.name = c.name.empty() ? c.attribute : c.name;
  np.T_W_C = lookAt(eye, fwd);
  np.hfov_rad = c.field_of_view;
  return np;
}

}  // namespace

Scene Sh3dLibrary::importHome(const std::string& name, const Sh3dImportOptions& options) const {
  return importHome(loadHome(name), "sweethome3d 7.0.2 (Debian): " + name + ".xml", options);
}

Scene Sh3dLibrary::importHome(const sh3d::Home& home, const std::string& source, const Sh3dImportOptions& options) const {
  using namespace sh3d;
  Scene scene;
  scene.name = home.name;
  if (scene.name.ends_with(".sh3d")) scene.name.resize(scene.name.size() - 5);
  scene.source = source;
  scene.licence = home.licence.empty() ? "CC-BY 3.0 / GPL (Sweet Home 3D examples)" : home.licence;

  // The room to cut, if any.
  const Room* cut = nullptr;
  poly2d::Polygon cut_poly;
  if (!options.room.empty()) {
    int k = 1;
    std::string want;
    cut = &findSh3dRoom(home, options.room, &want, &k);
    for (const auto& p : cut->points) cut_poly.emplace_back(p[0], p[1]);
    cut_poly = poly2d::cleaned(cut_poly, 1e-6);
    scene.name += "_" + want;
    for (auto& ch : scene.name) {
      if (ch == ' ' || ch == '#') ch = '_';
    }
    if (k > 1) scene.name += std::to_string(k);
  }

  auto pieceShown = [&](const Piece& p) { return p.visible && home.levelViewable(p.level); };
  // Openings: every shown door or window on a viewable level (none in a cut room: closed).
  std::vector<Opening> openings;
  if (!cut) {
    for (const auto& p : home.pieces) {
      if (p.kind != PieceKind::kDoorOrWindow || !pieceShown(p)) continue;
      const double ge = home.levelElevation(p.level) + p.elevation;
      openings.push_back({&p, ge, ge + p.height});
    }
  }
  // Distance from a plan point to the cut room outline, and wall selection for cuts.
  auto nearCut = [&](const Wall& w) {
    if (!cut || w.level != cut->level) return !cut;
    const Vec2d s(w.x_start, w.y_start), e(w.x_end, w.y_end);
    const double len = (e - s).norm();
    const int n = std::max(2, static_cast<int>(len / 5.0) + 1);
    for (int i = 0; i <= n; ++i) {
      const Vec2d q = s + (e - s) * (static_cast<double>(i) / n);
      double d = 1e300;
      for (std::size_t k = 0; k < cut_poly.size(); ++k) {
        d = std::min(d, poly2d::segmentDistance(q, cut_poly[k], cut_poly[(k + 1) % cut_poly.size()]));
      }
      if (d <= w.thickness / 2 + 2.0) return true;
    }
    return false;
  };

  // Staircase holes join the levels of a whole home; a cut room stays closed (none).
  const std::vector<StairHole> holes = cut ? std::vector<StairHole>{} : stairHoles(home, *this);
  Aabb building;
  std::vector<const Wall*> walls_used;
  for (const auto& w : home.walls) {
    if (!home.levelViewable(w.level) || !nearCut(w)) continue;
    Mesh m = buildWallMesh(home, w, openings);
    if (m.numTriangles() == 0) continue;
    building.extend(m.bounds());
    scene.addLabelledMesh(std::move(m), "wall", true, w.id);
    walls_used.push_back(&w);
  }
  for (const auto& r : home.rooms) {
    if (!home.levelViewable(r.level)) continue;
    if (cut && &r != cut) continue;
    const std::size_t before = scene.objects.size();
    addRoomMeshes(home, r, scene, r.name, holes);
    for (std::size_t i = before; i < scene.objects.size(); ++i) building.extend(scene.objects[i].aabb_W);
    RoomInfo ri;
    ri.name = r.name;
    const Level* lvl = r.level.empty() ? nullptr : home.findLevel(r.level);
    ri.floor_z_m = static_cast<float>((lvl ? lvl->elevation : 0.0) / 100.0);
    ri.ceiling_z_m = static_cast<float>(((lvl ? lvl->elevation + lvl->height : home.wall_height)) / 100.0);
    for (const auto& p : r.points) ri.polygon_W.emplace_back(static_cast<float>(p[0] / 100), static_cast<float>(-p[1] / 100));
    scene.rooms.push_back(ri);
  }
  if (cut) {
    // Close the room: where its outline has no wall beside it, add a synthetic wall strip.
    std::vector<std::vector<std::array<Vec2d, 4>>> quads;
    for (const Wall* w : walls_used) quads.push_back(wallQuads(home, *w));
    const double t_cm = options.closure_wall_thickness_m * 100.0;
    const double area_sign = poly2d::signedArea(cut_poly) > 0 ? 1.0 : -1.0;
    const Level* lvl = cut->level.empty() ? nullptr : home.findLevel(cut->level);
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
    if (closure.numTriangles() > 0) {
      building.extend(closure.bounds());
      scene.addLabelledMesh(std::move(closure), "wall", true, "closure");
    }
  }

  for (const auto& p : home.pieces) {
    if (!pieceShown(p)) continue;
    const bool door = pieceIsDoor(p);
    const bool frame = idSuffix(p.catalog_id).ends_with("Frame");
    if (cut) {
      if (p.kind == PieceKind::kDoorOrWindow) continue;  // openings are closed in a cut room
      if (p.level != cut->level || !poly2d::contains(cut_poly, Vec2d(p.x, p.y))) continue;
    } else if (door && !frame && !options.keep_door_models) {
      continue;
    }
    const ObjModel& m = model(p.model);
    PieceMeshInput in{&p, &m, &builtin_materials_, {}, home.levelElevation(p.level)};
    for (const auto& lib : m.mtllibs) in.libs.push_back(&mtllib(dirOf(p.model) + lib));
    Mesh mesh = buildPieceMesh(in);
    mesh.validate(jarPath() + "!" + p.model);
    scene.addLabelledMesh(std::move(mesh), pieceClass(p), pieceStructural(p), p.name + " [" + p.catalog_id + "]");
  }

  // Bounds: the building (walls, floors, ceilings), raised to any structural piece (roofs)
  // standing over it; the garden and furniture outside do not count.
  if (building.empty()) throw FormatError(source + ": the home has no walls or rooms to import");
  scene.bounds_W = building;
  for (const auto& o : scene.objects) {
    if (!o.structural || o.aabb_W.empty()) continue;
    const Vec3f c = o.aabb_W.center();
    if (c.x() >= building.min.x() && c.x() <= building.max.x() && c.y() >= building.min.y() && c.y() <= building.max.y()) {
      scene.bounds_W.max.z() = std::max(scene.bounds_W.max.z(), o.aabb_W.max.z());
    }
  }
  for (const auto& c : home.cameras) {
    if (c.attribute == "storedCamera" || c.attribute == "observerCamera") {
      scene.cameras.push_back(cameraPose(c));
    }
  }
  scene.start_T_W_C = defaultStartPose(scene);
  if (!cut) {
    for (const auto& c : home.cameras) {
      if (c.attribute != "storedCamera") continue;
      const NamedPose np = cameraPose(c);
      if (scene.bounds_W.contains(np.T_W_C.translation())) {
        scene.start_T_W_C = np.T_W_C;
        break;
      }
    }
  }
  scene.validate(source);
  return scene;
}

}  // namespace occamview
