#include "occamview/scene/dataset_loaders.h"

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>

#include "occamview/core/error.h"
#include "occamview/core/ply_io.h"
#include "occamview/scene/scene_io.h"

namespace occamview {
namespace fs = std::filesystem;

namespace {

// Builds the object table from raw per-face ids and a class lookup; remaps face ids in place.
void buildObjectTable(Scene& s, const std::vector<std::int64_t>& raw_ids,
                      const std::function<std::string(std::int64_t)>& class_of, const std::string& prefix) {
  std::vector<std::int64_t> uniq(raw_ids);
  std::sort(uniq.begin(), uniq.end());
  uniq.erase(std::unique(uniq.begin(), uniq.end()), uniq.end());
  std::map<std::int64_t, std::int32_t> remap;
  for (auto id : uniq) {
    std::string cls = class_of(id);
    const bool unlabeled = cls.empty();
    if (unlabeled) cls = "unlabeled";
    const std::int32_t k = s.addObject(cls, unlabeled || isStructuralClass(cls), prefix + std::to_string(id));
    remap[id] = k;
  }
  for (std::size_t f = 0; f < raw_ids.size(); ++f) s.mesh.face_instance[f] = remap[raw_ids[f]];
}

}  // namespace

Scene loadReplica(const std::string& dir) {
  const fs::path d(dir);
  const std::string sem_path = (d / "habitat" / "mesh_semantic.ply").string();
  const std::string info_path = (d / "habitat" / "info_semantic.json").string();
  const std::string rgb_path = (d / "mesh.ply").string();
  for (const auto& p : {sem_path, info_path, rgb_path}) {
    if (!fs::exists(p)) throw IoError("Replica scene " + dir + ": missing file " + p);
  }
  const PlyData sem = readPly(sem_path);
  sem.require("face", sem_path).require("object_id", sem_path);
  Scene s;
  s.name = d.filename().string();
  std::vector<std::int64_t> raw;
  s.mesh = meshFromPly(sem, sem_path, &raw);  // quads → (0,1,2), (0,2,3), both keep the id
  // Replica writes some triangles as quads (a, b, c, c): their second half has no area. Dropped.
  const std::vector<std::uint8_t> degenerate = s.mesh.degenerateTriangles();
  s.mesh.removeTriangles(degenerate);
  {
    std::size_t w = 0;
    for (std::size_t t = 0; t < raw.size(); ++t)
      if (!degenerate[t]) raw[w++] = raw[t];
    raw.resize(w);
  }
  // Colours from mesh.ply when it matches vertex for vertex.
  const PlyData rgb = readPly(rgb_path);
  const PlyElement& rv = rgb.require("vertex", rgb_path);
  if (rv.count == s.mesh.numVertices() && rv.find("red") && rv.find("green") && rv.find("blue")) {
    s.mesh.vertex_colors.resize(rv.count);
    for (std::size_t i = 0; i < rv.count; ++i) {
      s.mesh.vertex_colors[i] = {static_cast<std::uint8_t>(rv.find("red")->values[i]),
                                 static_cast<std::uint8_t>(rv.find("green")->values[i]),
                                 static_cast<std::uint8_t>(rv.find("blue")->values[i])};
    }
  }
  std::ifstream jf(info_path);
  nlohmann::json info;
  try {
    info = nlohmann::json::parse(jf);
  } catch (const nlohmann::json::exception& e) {
    throw FormatError(info_path + ": malformed JSON: " + e.what());
  }
  std::map<std::int64_t, std::string> class_name;
  if (!info.contains("classes") || !info["classes"].is_array()) {
    throw FormatError(info_path + ": field 'classes' must be an array");
  }
  for (const auto& c : info["classes"]) {
    if (!c.contains("id") || !c.contains("name")) {
      throw FormatError(info_path + ": a 'classes' entry lacks 'id' or 'name': " + c.dump());
    }
    class_name[c["id"].get<std::int64_t>()] = c["name"].get<std::string>();
  }
  std::map<std::int64_t, std::int64_t> label;
  if (info.contains("id_to_label")) {
    const auto& l = info["id_to_label"];
    if (!l.is_array()) throw FormatError(info_path + ": field 'id_to_label' must be an array");
    for (std::size_t i = 0; i < l.size(); ++i) label[static_cast<std::int64_t>(i)] = l[i].get<std::int64_t>();
  }
  if (info.contains("objects")) {
    for (const auto& o : info["objects"]) {
      if (!o.contains("id") || !o.contains("class_id")) {
        throw FormatError(info_path + ": an 'objects' entry lacks 'id' or 'class_id': " + o.dump());
      }
      label.emplace(o["id"].get<std::int64_t>(), o["class_id"].get<std::int64_t>());
    }
  }
  buildObjectTable(
      s, raw,
      [&](std::int64_t id) -> std::string {
        const auto it = label.find(id);
        if (it == label.end() || it->second < 0) return {};
        const auto c = class_name.find(it->second);
        return c == class_name.end() ? std::string() : c->second;
      },
      "replica:");
  s.recomputeObjectBoxes();
  s.bounds_W = s.mesh.bounds();
  s.start_T_W_C = defaultStartPose(s);
  s.source = "Replica (Habitat layout): " + fs::absolute(d).string();
  s.licence = "Replica dataset licence (Meta research terms)";
  s.validate(dir);
  return s;
}

Scene loadMp3d(const std::string& dir, const std::string& scene_id) {
  const fs::path d(dir);
  const std::string sem_path = (d / (scene_id + "_semantic.ply")).string();
  const std::string house_path = (d / (scene_id + ".house")).string();
  for (const auto& p : {sem_path, house_path}) {
    if (!fs::exists(p)) throw IoError("MP3D scene " + scene_id + ": missing file " + p);
  }
  const PlyData sem = readPly(sem_path);
  sem.require("face", sem_path).require("object_id", sem_path);
  Scene s;
  s.name = scene_id;
  std::vector<std::int64_t> raw;
  s.mesh = meshFromPly(sem, sem_path, &raw);
  std::ifstream hf(house_path);
  std::string line;
  if (!std::getline(hf, line) || line.rfind("ASCII", 0) != 0) {
    throw FormatError(house_path + ": line 1 must be the header 'ASCII 1.1', got '" + line + "'");
  }
  std::map<std::int64_t, std::string> category_mpcat40;  // C: category index → mpcat40 name
  std::map<std::int64_t, std::int64_t> object_category;  // O: object index → category index
  int line_no = 1;
  while (std::getline(hf, line)) {
    ++line_no;
    std::istringstream ls(line);
    std::string kind;
    ls >> kind;
    if (kind == "C") {
      std::int64_t ci, mi, m40;
      std::string raw_name, m40_name;
      if (!(ls >> ci >> mi >> raw_name >> m40 >> m40_name)) {
        throw FormatError(house_path + ":" + std::to_string(line_no) + ": malformed C record");
      }
      for (auto& ch : m40_name) {
        if (ch == '#') ch = ' ';
      }
      category_mpcat40[ci] = m40_name;
    } else if (kind == "O") {
      std::int64_t oi, ri, ci;
      if (!(ls >> oi >> ri >> ci)) {
        throw FormatError(house_path + ":" + std::to_string(line_no) + ": malformed O record");
      }
      object_category[oi] = ci;
    }
  }
  buildObjectTable(
      s, raw,
      [&](std::int64_t id) -> std::string {
        const auto o = object_category.find(id);
        if (id < 0 || o == object_category.end()) return {};
        const auto c = category_mpcat40.find(o->second);
        if (c == category_mpcat40.end() || c->second == "void" || c->second == "unlabeled") return {};
        return c->second;
      },
      "mp3d:");
  s.recomputeObjectBoxes();
  s.bounds_W = s.mesh.bounds();
  s.start_T_W_C = defaultStartPose(s);
  s.source = "Matterport3D (Habitat layout): " + fs::absolute(d).string() + " " + scene_id;
  s.licence = "Matterport3D terms of use";
  s.validate(dir);
  return s;
}

}  // namespace occamview
