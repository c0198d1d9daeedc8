#include "occamview/scene/scene_io.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <random>

#include "occamview/core/error.h"
#include "occamview/core/json_io.h"
#include "occamview/core/ply_io.h"
#include "occamview/scene/dataset_loaders.h"

namespace occamview {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

json vec3(const Vec3f& v) { return json::array({v.x(), v.y(), v.z()}); }

Vec3f readVec3(const json& j, const std::string& file, const std::string& field) {
  if (!j.is_array() || j.size() != 3 || !j[0].is_number() || !j[1].is_number() || !j[2].is_number()) {
    throw FormatError(file + ": field '" + field + "' must be an array of 3 numbers, got " + j.dump());
  }
  return {j[0].get<float>(), j[1].get<float>(), j[2].get<float>()};
}

template <typename T>
T field(const json& j, const char* name, const std::string& file, const std::string& ctx) {
  if (!j.contains(name)) throw FormatError(file + ": " + ctx + " has no field '" + name + "'");
  try {
    return j.at(name).get<T>();
  } catch (const json::exception& e) {
    throw FormatError(file + ": " + ctx + " field '" + name + "' has the wrong type: " + j.at(name).dump());
  }
}

void writeText(const std::string& path, const std::string& text) {
  std::ofstream f(path, std::ios::trunc);
  if (!f) throw IoError("cannot open " + path + " for writing");
  f << text;
  if (!f) throw IoError("writing " + path + " failed");
}

}  // namespace

void writeMeshPly(const Mesh& mesh, const std::string& path) {
  mesh.validate(path);
  PlyData d;
  d.comments.push_back("OccamView scene mesh; face object_id = instance id");
  PlyElement v{"vertex", mesh.numVertices(), {}};
  for (int a = 0; a < 3; ++a) {
    PlyProperty p{std::string(1, "xyz"[a]), PlyType::kFloat32};
    p.values.reserve(mesh.numVertices());
    for (const auto& q : mesh.positions_W) p.values.push_back(q[a]);
    v.properties.push_back(std::move(p));
  }
  const char* cn[3] = {"red", "green", "blue"};
  if (!mesh.vertex_colors.empty()) {
    for (int a = 0; a < 3; ++a) {
      PlyProperty p{cn[a], PlyType::kUint8};
      for (const auto& c : mesh.vertex_colors) p.values.push_back(c[a]);
      v.properties.push_back(std::move(p));
    }
  }
  PlyElement f{"face", mesh.numTriangles(), {}};
  PlyProperty idx{"vertex_indices", PlyType::kInt32, true, PlyType::kUint8};
  idx.values.reserve(mesh.numTriangles() * 3);
  idx.list_offsets.reserve(mesh.numTriangles() + 1);
  idx.list_offsets.push_back(0);
  for (const auto& t : mesh.triangles) {
    for (auto i : t) idx.values.push_back(i);
    idx.list_offsets.push_back(static_cast<std::uint32_t>(idx.values.size()));
  }
  f.properties.push_back(std::move(idx));
  for (int a = 0; a < 3; ++a) {
    PlyProperty p{cn[a], PlyType::kUint8};
    for (const auto& c : mesh.face_colors) p.values.push_back(c[a]);
    f.properties.push_back(std::move(p));
  }
  PlyProperty oid{"object_id", PlyType::kInt32};
  oid.values.assign(mesh.face_instance.begin(), mesh.face_instance.end());
  f.properties.push_back(std::move(oid));
  d.elements.push_back(std::move(v));
  d.elements.push_back(std::move(f));
  writePly(path, d);
}

namespace {

/// A colour channel as stored: integers 0..255, floats 0..1 (scaled); clamped, NaN as 0.
std::uint8_t channel(double v, const PlyProperty& p) {
  if (p.type == PlyType::kFloat32 || p.type == PlyType::kFloat64) v *= 255.0;
  if (!(v > 0)) return 0;
  return v >= 255 ? 255 : static_cast<std::uint8_t>(v + 0.5 * (p.type == PlyType::kFloat32 || p.type == PlyType::kFloat64));
}

}  // namespace

Mesh meshFromPly(const PlyData& d, const std::string& path, std::vector<std::int64_t>* face_ids) {
  const PlyElement& v = d.require("vertex", path);
  const PlyElement& f = d.require("face", path);
  Mesh m;
  const auto& x = v.require("x", path).values;
  const auto& y = v.require("y", path).values;
  const auto& z = v.require("z", path).values;
  m.positions_W.resize(v.count);
  for (std::size_t i = 0; i < v.count; ++i) {
    m.positions_W[i] = Vec3f(static_cast<float>(x[i]), static_cast<float>(y[i]), static_cast<float>(z[i]));
  }
  if (v.find("red") && v.find("green") && v.find("blue")) {
    const PlyProperty &r = *v.find("red"), &g = *v.find("green"), &b = *v.find("blue");
    m.vertex_colors.resize(v.count);
    for (std::size_t i = 0; i < v.count; ++i) {
      m.vertex_colors[i] = {channel(r.values[i], r), channel(g.values[i], g), channel(b.values[i], b)};
    }
  }
  // "vertex_indices" (this project, most writers) or "vertex_index" (the PLY paper's name).
  const PlyProperty& idx =
      f.find("vertex_indices") || !f.find("vertex_index") ? f.require("vertex_indices", path) : *f.find("vertex_index");
  if (!idx.is_list) throw FormatError(path + ": face property 'vertex_indices' is not a list");
  const PlyProperty* oid = f.find("object_id");
  const PlyProperty *fr = f.find("red"), *fg = f.find("green"), *fb = f.find("blue");
  if (face_ids) face_ids->clear();
  for (std::size_t r = 0; r < f.count; ++r) {
    const auto b = idx.list_offsets[r], e = idx.list_offsets[r + 1];
    if (e - b < 3) {
      throw FormatError(path + ": face " + std::to_string(r) + " has " + std::to_string(e - b) + " vertices (needs at least 3)");
    }
    Rgb8 c{200, 200, 200};
    if (fr && fg && fb) {
      c = {channel(fr->values[r], *fr), channel(fg->values[r], *fg), channel(fb->values[r], *fb)};
    }
    const double raw_id = oid ? oid->values[r] : 0.0;
    if (!(std::abs(raw_id) < 9e15))
      throw FormatError(path + ": face " + std::to_string(r) + " has object_id " + std::to_string(raw_id));
    const auto id = static_cast<std::int64_t>(raw_id);
    // Fan triangulation: quads (0,1,2,3) become (0,1,2) and (0,2,3), as Replica requires.
    for (auto k = b; k < e; ++k) {  // checked as read (a double), before any conversion
      const double i = idx.values[k];
      if (!(i >= 0 && i < static_cast<double>(v.count)) || i != std::floor(i)) {
        throw FormatError(path + ": face " + std::to_string(r) + " has vertex index " + std::to_string(i) + ", not in 0.." +
                          std::to_string(v.count) + " - 1");
      }
    }
    for (auto k = b + 1; k + 1 < e; ++k) {
      std::array<std::uint32_t, 3> t{static_cast<std::uint32_t>(idx.values[b]), static_cast<std::uint32_t>(idx.values[k]),
                                     static_cast<std::uint32_t>(idx.values[k + 1])};
      m.triangles.push_back(t);
      m.face_colors.push_back(c);
      m.face_instance.push_back(0);
      if (face_ids) face_ids->push_back(id);
    }
  }
  if (!(fr && fg && fb) && !m.vertex_colors.empty()) {
    for (std::size_t t = 0; t < m.numTriangles(); ++t) m.face_colors[t] = m.vertex_colors[m.triangles[t][0]];
  }
  return m;
}

Mesh readMeshPly(const std::string& path) {
  std::vector<std::int64_t> ids;
  Mesh m = meshFromPly(readPly(path), path, &ids);
  for (std::size_t t = 0; t < ids.size(); ++t) {
    if (ids[t] < 0 || ids[t] > std::numeric_limits<std::int32_t>::max()) {
      throw FormatError(path + ": face object_id " + std::to_string(ids[t]) + " is not a valid instance id");
    }
    m.face_instance[t] = static_cast<std::int32_t>(ids[t]);
  }
  m.validate(path);
  return m;
}

bool isSceneDir(const std::string& dir) {
  std::error_code ec;
  const fs::path sj = fs::path(dir) / "scene.json";
  if (!fs::is_regular_file(sj, ec)) return false;
  try {
    const json j = readJsonFile(sj.string());
    return j.is_object() && j.value("format", "") == "occamview-scene";
  } catch (const Error&) {
    return false;
  }
}

void writeSceneDir(const Scene& scene, const std::string& dir, bool overwrite) {
  std::error_code ec;
  if (fs::exists(fs::symlink_status(dir, ec))) {
    const bool empty_dir = fs::is_directory(dir, ec) && fs::is_empty(dir, ec);
    if (!empty_dir) {
      if (!isSceneDir(dir)) {
        throw ConfigError(dir +
                          " exists and is not a scene directory written by occamview; nothing was written "
                          "(choose another output path)");
      }
      if (!overwrite)
        throw ConfigError(dir + " is a scene directory already; --overwrite (overwrite=True in Python) replaces it");
      // Replaced whole: only when it holds nothing but the scene's own files.
      std::vector<std::string> others;
      for (const auto& e : fs::directory_iterator(dir, ec)) {
        const std::string name = e.path().filename().string();
        if (name != "mesh.ply" && name != "objects.json" && name != "scene.json")
          others.push_back(name + (e.is_directory(ec) ? "/" : ""));
      }
      std::sort(others.begin(), others.end());
      if (!others.empty()) {
        std::string list;
        for (std::size_t i = 0; i < others.size() && i < 10; ++i) list += (i ? ", " : "") + others[i];
        if (others.size() > 10) list += " and " + std::to_string(others.size() - 10) + " more";
        throw ConfigError(dir + " is a scene directory, but holds files that occamview does not write: " + list +
                          "; --overwrite replaces only a scene directory of its own files, so nothing was removed or "
                          "written (move them, or choose another output path)");
      }
    }
  }
  scene.validate("scene '" + scene.name + "'");
  const fs::path target = fs::absolute(dir);
  const fs::path parent = target.parent_path();
  fs::create_directories(parent, ec);
  if (ec) throw IoError("cannot create " + parent.string() + ": " + ec.message());
  std::random_device rd;
  const fs::path tmp = parent / (target.filename().string() + ".tmp-" + std::to_string(rd()));
  fs::create_directories(tmp, ec);
  if (ec) throw IoError("cannot create " + tmp.string() + ": " + ec.message());
  try {
    writeMeshPly(scene.mesh, (tmp / "mesh.ply").string());
    json objs = json::array();
    for (const auto& o : scene.objects) {
      json jo{{"id", o.id}, {"class", o.class_name}, {"structural", o.structural}, {"source_name", o.source_name}};
      if (!o.aabb_W.empty()) {
        jo["aabb_min"] = vec3(o.aabb_W.min);
        jo["aabb_max"] = vec3(o.aabb_W.max);
      }
      objs.push_back(jo);
    }
    writeText((tmp / "objects.json").string(), objs.dump(1));
    json cams = json::array();
    for (const auto& c : scene.cameras) {
      cams.push_back({{"name", c.name}, {"pose", formatPoseTum(c.T_W_C)}, {"hfov_rad", c.hfov_rad}});
    }
    json rooms = json::array();
    for (const auto& r : scene.rooms) {
      json poly = json::array();
      for (const auto& p : r.polygon_W) poly.push_back({p.x(), p.y()});
      rooms.push_back({{"name", r.name}, {"floor_z_m", r.floor_z_m}, {"ceiling_z_m", r.ceiling_z_m}, {"polygon", poly}});
    }
    json sj{{"format", "occamview-scene"},
            {"version", kSceneFormatVersion},
            {"name", scene.name},
            {"bounds_min", vec3(scene.bounds_W.min)},
            {"bounds_max", vec3(scene.bounds_W.max)},
            {"start_pose", formatPoseTum(scene.start_T_W_C)},
            {"cameras", cams},
            {"rooms", rooms},
            {"source", scene.source},
            {"licence", scene.licence}};
    writeText((tmp / "scene.json").string(), sj.dump(1));
    // Swap into place: an existing directory is moved aside first and removed after.
    const fs::path old = parent / (target.filename().string() + ".old-" + std::to_string(rd()));
    const bool had = fs::exists(target);
    if (had) fs::rename(target, old);
    fs::rename(tmp, target);
    if (had) fs::remove_all(old);
  } catch (...) {
    fs::remove_all(tmp, ec);
    throw;
  }
}

namespace {
Scene readSceneDirFields(const std::string& dir);
}  // namespace

Scene readSceneDir(const std::string& dir) {
  try {
    return readSceneDirFields(dir);
  } catch (const nlohmann::json::exception& e) {  // a field of the wrong JSON type the checks above missed
    throw FormatError(dir + ": a field of scene.json or objects.json has the wrong type: " + e.what());
  }
}

namespace {

Scene readSceneDirFields(const std::string& dir) {
  const fs::path d(dir);
  if (!fs::is_directory(d)) throw IoError("scene directory " + dir + " does not exist");
  Scene s;
  const std::string sj_path = (d / "scene.json").string();
  const json sj = readJsonFile(sj_path);
  if (!sj.is_object() || sj.value("format", "") != "occamview-scene") {
    throw FormatError(sj_path + ": field 'format' must be \"occamview-scene\"");
  }
  const int version = field<int>(sj, "version", sj_path, "scene");
  if (version != kSceneFormatVersion) {
    throw FormatError(sj_path + ": field 'version' is " + std::to_string(version) + ", this build reads " +
                      std::to_string(kSceneFormatVersion));
  }
  s.name = field<std::string>(sj, "name", sj_path, "scene");
  if (!sj.contains("bounds_min") || !sj.contains("bounds_max")) {
    throw FormatError(sj_path + ": scene needs 'bounds_min' and 'bounds_max'");
  }
  s.bounds_W.min = readVec3(sj["bounds_min"], sj_path, "bounds_min");
  s.bounds_W.max = readVec3(sj["bounds_max"], sj_path, "bounds_max");
  s.start_T_W_C = parsePoseTum(field<std::string>(sj, "start_pose", sj_path, "scene"), sj_path + ": field 'start_pose'");
  s.source = sj.value("source", "");
  s.licence = sj.value("licence", "");
  for (const auto& c : sj.value("cameras", json::array())) {
    NamedPose np;
    np.name = field<std::string>(c, "name", sj_path, "camera");
    np.T_W_C = parsePoseTum(field<std::string>(c, "pose", sj_path, "camera '" + np.name + "'"),
                            sj_path + ": camera '" + np.name + "' pose");
    np.hfov_rad = c.value("hfov_rad", 0.0);
    s.cameras.push_back(np);
  }
  for (const auto& r : sj.value("rooms", json::array())) {
    RoomInfo ri;
    ri.name = r.value("name", "");
    ri.floor_z_m = field<float>(r, "floor_z_m", sj_path, "room '" + ri.name + "'");
    ri.ceiling_z_m = field<float>(r, "ceiling_z_m", sj_path, "room '" + ri.name + "'");
    for (const auto& p : field<json>(r, "polygon", sj_path, "room '" + ri.name + "'")) {
      if (!p.is_array() || p.size() != 2) {
        throw FormatError(sj_path + ": room '" + ri.name + "' polygon point " + p.dump() + " is not [x, y]");
      }
      ri.polygon_W.emplace_back(p[0].get<float>(), p[1].get<float>());
    }
    s.rooms.push_back(ri);
  }
  const std::string oj_path = (d / "objects.json").string();
  const json oj = readJsonFile(oj_path);
  if (!oj.is_array()) throw FormatError(oj_path + ": must be a JSON array of objects");
  for (const auto& o : oj) {
    ObjectInfo oi;
    oi.id = field<std::int32_t>(o, "id", oj_path, "object");
    const std::string ctx = "object " + std::to_string(oi.id);
    oi.class_name = field<std::string>(o, "class", oj_path, ctx);
    oi.structural = field<bool>(o, "structural", oj_path, ctx);
    oi.source_name = o.value("source_name", "");
    if (o.contains("aabb_min") != o.contains("aabb_max")) {
      throw FormatError(oj_path + ": " + ctx + ": give both aabb_min and aabb_max, or neither");
    }
    if (o.contains("aabb_min")) {
      oi.aabb_W.min = readVec3(o["aabb_min"], oj_path, ctx + " aabb_min");
      oi.aabb_W.max = readVec3(o["aabb_max"], oj_path, ctx + " aabb_max");
    }
    s.objects.push_back(oi);
  }
  const std::string mesh_path = (d / "mesh.ply").string();
  s.mesh = readMeshPly(mesh_path);
  // What every consumer needs of the mesh, said with the file's name (an evaluator or a
  // simulator would otherwise fail later on a setting that is not at fault).
  for (std::size_t i = 0; i < s.mesh.positions_W.size(); ++i) {
    const float r = s.mesh.positions_W[i].cwiseAbs().maxCoeff();
    if (!(r <= kMaxCoordinateM)) {
      throw FormatError(mesh_path + ": vertex " + std::to_string(i) + " lies " + std::to_string(r) +
                        " m from the origin (more than " + std::to_string(kMaxCoordinateM) + " m: wrong units, or garbage)");
    }
  }
  if (s.mesh.numTriangles() == 0) throw FormatError(mesh_path + ": the mesh has no triangles");
  if (!(s.mesh.area() > 0)) throw FormatError(mesh_path + ": the mesh has no area (every triangle is degenerate)");
  s.validate(dir);
  return s;
}

}  // namespace

}  // namespace occamview
