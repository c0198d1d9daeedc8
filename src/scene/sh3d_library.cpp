// The Sweet Home 3D library: the jar's example homes, furniture catalogue, OBJ models and
// material tables, and the class of each piece (sh3d.md §6, §7).

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <sstream>

#include "occamview/core/error.h"
#include "occamview/scene/sh3d_importer.h"
#include "sh3d_geometry.h"

#ifndef OCCAMVIEW_DATA_DIR
#define OCCAMVIEW_DATA_DIR ".data"
#endif

namespace occamview {

std::string sh3d::idSuffix(const std::string& id) {
  const auto p = id.find('#');
  return p == std::string::npos ? id : id.substr(p + 1);
}

namespace {

using sh3d::idSuffix;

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

}  // namespace occamview
