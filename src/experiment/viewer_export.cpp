// `occamview view`: run directories → a static page (docs/viewer.md). Everything the page shows
// is prepared here; the script (viewer/src) only draws it and handles the controls.

#include "occamview/experiment/viewer_export.h"

#include <dlfcn.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <random>
#include <unordered_map>

#include "occamview/core/error.h"
#include "occamview/core/file_io.h"
#include "occamview/core/json_io.h"
#include "occamview/core/ply_io.h"
#include "occamview/core/pose.h"
#include "occamview/core/trajectory_io.h"
#include "occamview/episode/output_dir.h"
#include "occamview/episode/planning_log.h"
#include "occamview/eval/metrics_json.h"
#include "occamview/scene/scene_io.h"

namespace occamview {

namespace fs = std::filesystem;
using json = nlohmann::json;

namespace {

constexpr const char* kMarker = "occamview-viewer.json";

template <typename T>
void appendRaw(std::string& out, T v) {
  char b[sizeof(T)];
  std::memcpy(b, &v, sizeof(T));
  out.append(b, sizeof(T));
}

std::uint8_t toByte(double v) { return static_cast<std::uint8_t>(std::clamp(std::lround(v), 0L, 255L)); }

/// Bit i of the result (LSB first within each byte) = bits[i] != 0.
std::string packBits(const std::vector<double>& bits) {
  std::string out((bits.size() + 7) / 8, '\0');
  for (std::size_t i = 0; i < bits.size(); ++i)
    if (bits[i] != 0) out[i / 8] = static_cast<char>(static_cast<unsigned char>(out[i / 8]) | (1u << (i % 8)));
  return out;
}

/// The scene directory a run names in config.json, resolved as ViewerOptions says; empty when none
/// is found.
fs::path resolveSceneDir(const fs::path& run, const json& config) {
  if (!config.contains("scene") || !config["scene"].contains("dir")) return {};
  const fs::path named = config["scene"]["dir"].get<std::string>();
  if (fs::exists(named / "mesh.ply")) return named;
  for (fs::path a = fs::absolute(run); a.has_parent_path() && a != a.parent_path(); a = a.parent_path()) {
    if (named.is_relative() && fs::exists(a / named / "mesh.ply")) return a / named;
    if (fs::exists(a / "scenes" / named.filename() / "mesh.ply")) return a / "scenes" / named.filename();
  }
  return {};
}

/// One run directory → the page's record of it (maps are written separately).
struct RunFiles {
  fs::path dir;
  RunMetrics metrics;
  json config;
  fs::path scene_dir;
};

RunFiles openRun(const std::string& dir, const ViewerOptions& o) {
  RunFiles r;
  r.dir = dir;
  if (!fs::is_directory(r.dir)) throw IoError("run directory " + dir + " does not exist");
  if (!fs::exists(r.dir / "metrics.json")) {
    throw FormatError(dir + ": no metrics.json (is this an episode run directory, as `occamview run -o` writes?)");
  }
  r.metrics = readRunMetrics(r.dir.string());
  r.config = readJsonFile((r.dir / "config.json").string());
  r.scene_dir = o.scene_dir.empty() ? resolveSceneDir(r.dir, r.config) : fs::path(o.scene_dir);
  return r;
}

// The timeline fields of one planning.jsonl step.
json planStepJson(const json& p, std::size_t k) {
  json s;
  s["index"] = k;
  s["frame"] = p.value("frame", 0);
  s["status"] = p.value("status", "");
  s["pool_size"] = p.value("pool_size", 0);
  s["objects"] = p.value("objects", 0);
  s["path_frames"] = p.value("path_frames", 0);
  s["changed_choice"] = p.value("changed_choice", false);
  if (p.contains("fallback")) s["fallback"] = p["fallback"];
  if (p.contains("chosen")) {
    s["chosen_key"] = p["chosen"].value("key", std::uint64_t{0});
    s["reason"] = p["chosen"].value("reason", "");
  }
  if (p.contains("geometric_choice_key")) s["geometric_key"] = p["geometric_choice_key"];
  if (p.contains("selection")) {
    const json& sel = p["selection"];
    s["floor_size"] = sel.contains("floor_size") ? sel["floor_size"] : json(nullptr);
    s["selection"] = sel;
  }
  if (p.contains("top_ig_geo")) s["top"] = p["top_ig_geo"];
  return s;
}

// The candidates (position, orientation, IG_geo, AC), floor set, choices and boxes of one
// planning_scene.jsonl step, added to its timeline entry `s`.
void addSceneStep(const json& sc, json& s) {
  json cands = json::array();
  for (const auto& c : sc.at("candidates")) {
    const Pose T = parsePoseTum(c.at("pose_tum").get<std::string>(), "planning_scene.jsonl: pose_tum");
    const Vec3f t = T.translation();
    const Eigen::Quaternionf q(T.linear());
    cands.push_back({{"key", c.at("key")},
                     {"p", {t.x(), t.y(), t.z()}},
                     {"q", {q.x(), q.y(), q.z(), q.w()}},
                     {"ig_geo", c.at("ig_geo")},
                     {"ac", c.at("ac")}});
  }
  s["candidates"] = cands;
  s["floor"] = sc.at("floor");
  s["chosen"] = sc.at("chosen");
  s["geometric"] = sc.at("geometric_choice");
  s["boxes"] = sc.at("objects");
}

// Proxy voxels (often 10^5 per step on a whole home): a script of their own per step, loaded when
// the step is shown, holding the voxel coordinates (uint16 xyz) and each voxel's object (uint16);
// the page puts them at the voxel centres, origin + (index + ½)·voxel_size. Returns the step's
// reference to its script, or null when the step has no proxy voxel (and no script is written).
json writeProxyScript(const json& sc, const std::string& key, const fs::path& data_dir) {
  const json& g = sc.at("grid");
  const long dx = g.at("dims")[0].get<long>(), dy = g.at("dims")[1].get<long>();
  std::string coords, owner;
  std::size_t count = 0;
  for (const auto& p2 : sc.at("proxies")) {
    const int object = p2.at("object").get<int>();
    for (const auto& l : p2.at("voxels")) {
      const long i = l.get<long>();
      for (long c : {i % dx, (i / dx) % dy, i / (dx * dy)})
        appendRaw(coords, static_cast<std::uint16_t>(std::clamp(c, 0L, 65535L)));
      appendRaw(owner, static_cast<std::uint16_t>(std::clamp(object, 0, 65535)));
      ++count;
    }
  }
  if (count == 0) return nullptr;
  const std::string name = "proxies" + key + ".js";
  const json pj = {{"voxel_size", g.at("voxel_size")},
                   {"origin", g.at("origin")},
                   {"coords", base64Encode(coords)},
                   {"objects", base64Encode(owner)}};
  writeFileAtomically((data_dir / name).string(),
                      "(window.OCCAMVIEW_PROXIES = window.OCCAMVIEW_PROXIES || {})[\"" + key + "\"] = " + pj.dump() + ";\n");
  return {{"file", "data/" + name}, {"key", key}, {"count", count}};
}

json stepsJson(const RunFiles& r, std::size_t run_index, const fs::path& data_dir, std::vector<std::string>& warnings) {
  std::vector<json> plan;
  if (fs::exists(r.dir / "planning.jsonl"))
    plan = readPlanningLog((r.dir / "planning.jsonl").string());
  else
    warnings.push_back(r.dir.string() + ": no planning.jsonl: the timeline has no planning steps");
  std::map<int, json> scene_by_step;
  if (fs::exists(r.dir / "planning_scene.jsonl")) {
    for (auto& s : readPlanningLog((r.dir / "planning_scene.jsonl").string())) {
      const int step = s.at("step").get<int>();
      scene_by_step[step] = std::move(s);
    }
  } else if (!plan.empty()) {
    warnings.push_back(r.dir.string() +
                       ": no planning_scene.jsonl (a run of an earlier version): candidates, "
                       "boxes and proxies are not shown");
  }
  json steps = json::array();
  for (std::size_t k = 0; k < plan.size(); ++k) {
    json s = planStepJson(plan[k], k);
    if (const auto it = scene_by_step.find(static_cast<int>(k)); it != scene_by_step.end()) {
      addSceneStep(it->second, s);
      json proxies = writeProxyScript(it->second, std::to_string(run_index) + "_" + std::to_string(k), data_dir);
      if (!proxies.is_null()) s["proxies"] = std::move(proxies);
    }
    steps.push_back(s);
  }
  return steps;
}

json metricsOf(const BudgetRecord& b) {
  json m;
  m["budget"] = b.budget;
  m["frames"] = b.frames;
  m["gaussians"] = b.metrics.gaussians;
  m["completion_ratio_pct"] = b.metrics.all.completion_ratio_pct;
  m["completion_cm"] = b.metrics.all.completion_cm;
  m["accuracy_cm"] = b.metrics.all.accuracy_cm;
  m["object_completion_ratio_pct"] = b.metrics.objects_observable.completion_ratio_pct;
  return m;
}

/// The scene record: the GT mesh (simplified if large) and the GT points of the coverage files.
json sceneJson(const fs::path& scene_dir, const RunFiles& first, const ViewerOptions& o, std::vector<std::string>& warnings) {
  json s;
  s["dir"] = scene_dir.string();
  if (!scene_dir.empty()) {
    Mesh mesh = readMeshPly((scene_dir / "mesh.ply").string());
    const std::size_t original = mesh.numTriangles();
    double cell = 0.02;
    while (mesh.numTriangles() > o.max_mesh_triangles && cell < 10.0) {
      mesh = simplifyByClustering(mesh, cell);
      cell *= 1.5;
    }
    std::string pos, col, idx;
    // Per-vertex colour: the vertex colours, or the colour of the last face using the vertex.
    std::vector<Rgb8> vc = mesh.vertex_colors;
    if (vc.size() != mesh.numVertices()) {
      vc.assign(mesh.numVertices(), Rgb8{{180, 180, 180}});
      for (std::size_t f = 0; f < mesh.numTriangles(); ++f)
        for (auto v : mesh.triangles[f]) vc[v] = mesh.face_colors[f];
    }
    for (std::size_t v = 0; v < mesh.numVertices(); ++v) {
      for (int a = 0; a < 3; ++a) appendRaw(pos, mesh.positions_W[v][a]);
      for (int a = 0; a < 3; ++a) col.push_back(static_cast<char>(vc[v][static_cast<std::size_t>(a)]));
    }
    for (const auto& t : mesh.triangles)
      for (auto v : t) appendRaw(idx, v);
    s["mesh"] = {{"triangles", mesh.numTriangles()},
                 {"original_triangles", original},
                 {"positions", base64Encode(pos)},
                 {"colors", base64Encode(col)},
                 {"indices", base64Encode(idx)}};
  } else {
    warnings.push_back(first.dir.string() +
                       ": the scene directory of config.json was not found: no GT mesh "
                       "(--scene DIR names it)");
  }
  // GT points, from the first budget's coverage file: positions quantised to uint16 over their
  // bounds, and which are observable.
  for (const BudgetRecord& br : first.metrics.budgets) {
    const fs::path cov = first.dir / ("coverage_f" + std::to_string(br.budget) + ".ply");
    if (!fs::exists(cov)) continue;
    const PlyData ply = readPly(cov.string());
    const PlyElement& v = ply.require("vertex", cov.string());
    const auto& x = v.require("x", cov.string()).values;
    const auto& y = v.require("y", cov.string()).values;
    const auto& z = v.require("z", cov.string()).values;
    Eigen::Vector3d lo = Eigen::Vector3d::Constant(1e30), hi = Eigen::Vector3d::Constant(-1e30);
    for (std::size_t i = 0; i < v.count; ++i) {
      const Eigen::Vector3d p(x[i], y[i], z[i]);
      lo = lo.cwiseMin(p);
      hi = hi.cwiseMax(p);
    }
    const Eigen::Vector3d step = ((hi - lo) / 65535.0).cwiseMax(1e-9);
    std::string q;
    for (std::size_t i = 0; i < v.count; ++i) {
      const Eigen::Vector3d p(x[i], y[i], z[i]);
      for (int a = 0; a < 3; ++a)
        appendRaw(q, static_cast<std::uint16_t>(std::clamp(std::lround((p[a] - lo[a]) / step[a]), 0L, 65535L)));
    }
    s["gt_points"] = {{"count", v.count},
                      {"origin", {lo.x(), lo.y(), lo.z()}},
                      {"step", {step.x(), step.y(), step.z()}},
                      {"positions", base64Encode(q)},
                      {"observable", base64Encode(packBits(v.require("observable", cov.string()).values))}};
    break;
  }
  return s;
}

void removeTree(const fs::path& p) {
  std::error_code ec;
  fs::remove_all(p, ec);
}

}  // namespace

std::string base64Encode(std::string_view bytes) {
  static const char* k = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((bytes.size() + 2) / 3 * 4);
  std::size_t i = 0;
  for (; i + 2 < bytes.size(); i += 3) {
    const unsigned v = (static_cast<unsigned char>(bytes[i]) << 16) | (static_cast<unsigned char>(bytes[i + 1]) << 8) |
                       static_cast<unsigned char>(bytes[i + 2]);
    out += k[(v >> 18) & 63];
    out += k[(v >> 12) & 63];
    out += k[(v >> 6) & 63];
    out += k[v & 63];
  }
  if (i < bytes.size()) {
    const bool two = i + 1 < bytes.size();
    const unsigned v = (static_cast<unsigned char>(bytes[i]) << 16) | (two ? static_cast<unsigned char>(bytes[i + 1]) << 8 : 0u);
    out += k[(v >> 18) & 63];
    out += k[(v >> 12) & 63];
    out += two ? k[(v >> 6) & 63] : '=';
    out += '=';
  }
  return out;
}

std::string splatBytes(const GaussianMap& map) {
  std::string out;
  out.reserve(map.size() * 32);
  const int sd = map.scaleDims();
  for (std::size_t i = 0; i < map.size(); ++i) {
    for (int a = 0; a < 3; ++a) appendRaw(out, map.means[3 * i + static_cast<std::size_t>(a)]);
    for (int a = 0; a < 3; ++a)
      appendRaw(out, std::exp(map.log_scales[static_cast<std::size_t>(sd) * i + static_cast<std::size_t>(sd == 3 ? a : 0)]));
    for (int a = 0; a < 3; ++a) out.push_back(static_cast<char>(toByte(255.0 * map.rgb[3 * i + static_cast<std::size_t>(a)])));
    out.push_back(static_cast<char>(toByte(255.0 / (1.0 + std::exp(-static_cast<double>(map.opacity_logits[i]))))));
    double q[4] = {1, 0, 0, 0};
    if (map.anisotropic() && map.rotations.size() == 4 * map.size()) {
      double n = 0;
      for (int a = 0; a < 4; ++a)
        n += map.rotations[4 * i + static_cast<std::size_t>(a)] * map.rotations[4 * i + static_cast<std::size_t>(a)];
      n = std::sqrt(n);
      if (n > 0)
        for (int a = 0; a < 4; ++a) q[a] = map.rotations[4 * i + static_cast<std::size_t>(a)] / n;
    }
    for (double c : q) out.push_back(static_cast<char>(toByte(c * 128.0 + 128.0)));
  }
  return out;
}

Mesh simplifyByClustering(const Mesh& mesh, double cell_m) {
  if (!(cell_m > 0)) throw ConfigError("simplifyByClustering: the cell size must be > 0, not " + std::to_string(cell_m));
  struct Cell {
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    Eigen::Vector3d rgb = Eigen::Vector3d::Zero();
    int n = 0;
    std::uint32_t out = 0;
  };
  const bool vcol = mesh.vertex_colors.size() == mesh.numVertices();
  std::vector<Eigen::Vector3d> vrgb(mesh.numVertices(), Eigen::Vector3d::Zero());
  if (vcol) {
    for (std::size_t v = 0; v < mesh.numVertices(); ++v)
      vrgb[v] = {double(mesh.vertex_colors[v][0]), double(mesh.vertex_colors[v][1]), double(mesh.vertex_colors[v][2])};
  } else {
    for (std::size_t f = 0; f < mesh.numTriangles(); ++f)
      for (auto v : mesh.triangles[f])
        vrgb[v] = {double(mesh.face_colors[f][0]), double(mesh.face_colors[f][1]), double(mesh.face_colors[f][2])};
  }
  // Cells keyed by their integer coordinates, numbered in order of first appearance (deterministic).
  std::unordered_map<std::uint64_t, std::uint32_t> cell_of;
  std::vector<Cell> cells;
  std::vector<std::uint32_t> vmap(mesh.numVertices());
  for (std::size_t v = 0; v < mesh.numVertices(); ++v) {
    const Vec3f& p = mesh.positions_W[v];
    std::uint64_t key = 0;
    for (int a = 0; a < 3; ++a) {
      const auto c = static_cast<std::int64_t>(std::floor(p[a] / cell_m)) + (1 << 20);
      key = (key << 21) | (static_cast<std::uint64_t>(std::clamp<std::int64_t>(c, 0, (1 << 21) - 1)));
    }
    auto [it, fresh] = cell_of.try_emplace(key, static_cast<std::uint32_t>(cells.size()));
    if (fresh) cells.emplace_back();
    Cell& c = cells[it->second];
    c.sum += p.cast<double>();
    c.rgb += vrgb[v];
    ++c.n;
    vmap[v] = it->second;
  }
  Mesh out;
  for (auto& c : cells) {
    c.out = static_cast<std::uint32_t>(out.positions_W.size());
    out.positions_W.push_back((c.sum / c.n).cast<float>());
    const Eigen::Vector3d m = c.rgb / c.n;
    out.vertex_colors.push_back(Rgb8{{toByte(m.x()), toByte(m.y()), toByte(m.z())}});
  }
  for (std::size_t f = 0; f < mesh.numTriangles(); ++f) {
    const auto& t = mesh.triangles[f];
    const std::uint32_t a = vmap[t[0]], b = vmap[t[1]], c = vmap[t[2]];
    if (a == b || b == c || a == c) continue;
    out.triangles.push_back({a, b, c});
    out.face_colors.push_back(mesh.face_colors[f]);
    out.face_instance.push_back(mesh.face_instance.empty() ? 0 : mesh.face_instance[f]);
  }
  return out;
}

std::string builtViewerBundle() {
  // Installed (cmake --install, a wheel): share/occamview/viewer/viewer.js beside the lib/ or bin/
  // directory of the file this code is in (libOccamView.so, or a binary linked statically).
  Dl_info info{};
  if (dladdr(reinterpret_cast<void*>(&builtViewerBundle), &info) != 0 && info.dli_fname) {
    std::error_code ec;
    const fs::path self = fs::weakly_canonical(fs::path(info.dli_fname), ec);
    if (!ec) {
      for (const fs::path& share : {self.parent_path().parent_path() / "share", self.parent_path() / "share"}) {
        const fs::path installed = share / "occamview" / "viewer" / "viewer.js";
        if (fs::is_regular_file(installed, ec)) return installed.string();
      }
    }
  }
#ifdef OCCAMVIEW_VIEWER_BUNDLE_PATH
  return OCCAMVIEW_VIEWER_BUNDLE_PATH;
#else
  return {};
#endif
}

namespace {

// The bundled viewer script: the option, $OCCAMVIEW_VIEWER_BUNDLE, or the one the build made.
std::string viewerBundle(const ViewerOptions& o) {
  std::string bundle = o.bundle_path;
  if (bundle.empty()) {
    const char* env = std::getenv("OCCAMVIEW_VIEWER_BUNDLE");
    bundle = env && *env ? env : builtViewerBundle();
  }
  if (bundle.empty() || !fs::exists(bundle)) {
    throw ConfigError("view: the viewer script " + (bundle.empty() ? std::string("was not built") : bundle + " does not exist") +
                      " (it is bundled from viewer/ when the project builds with Node.js: run scripts/setup, then "
                      "scripts/build; or set OCCAMVIEW_VIEWER_BUNDLE)");
  }
  return bundle;
}

// Only an empty directory or a viewer written earlier may be replaced.
void checkViewerTarget(const fs::path& target, const std::string& out_dir) {
  std::error_code ec;
  if (!fs::exists(fs::symlink_status(target, ec))) return;
  const bool empty_dir = fs::is_directory(target, ec) && fs::is_empty(target, ec);
  if (!empty_dir && !fs::exists(target / kMarker)) {
    throw ConfigError(out_dir +
                      " exists and is not a viewer written by occamview view; nothing was written "
                      "(choose another output directory)");
  }
  if (!empty_dir) {
    // A viewer is replaced whole: only when it holds nothing but what `view` writes.
    const std::vector<std::string> others = foreignEntries(target.string(), viewerOutputKind());
    if (!others.empty()) {
      throw ConfigError(out_dir + " is a viewer, but holds files that occamview view does not write: " + listNames(others) +
                        "; nothing was removed or written (move them, or choose another output directory)");
    }
  }
}

// Each budget's metrics, with its 3DGS map written as a script of its own and its coverage bits.
json budgetsJson(const RunFiles& r, std::size_t i, const fs::path& data_dir, std::vector<std::string>& warnings) {
  json budgets = json::array();
  for (const auto& b : r.metrics.budgets) {
    json jb = metricsOf(b);
    const int B = b.budget;
    const fs::path map = r.dir / ("map_f" + std::to_string(B) + ".ply");
    if (fs::exists(map)) {
      const GaussianMap g = loadGaussianPly(map.string());
      const std::string name = "map" + std::to_string(i) + "_f" + std::to_string(B) + ".js";
      const std::string key = std::to_string(i) + "_" + std::to_string(B);
      writeFileAtomically((data_dir / name).string(), "(window.OCCAMVIEW_SPLATS = window.OCCAMVIEW_SPLATS || {})[\"" + key +
                                                          "\"] = \"" + base64Encode(splatBytes(g)) + "\";\n");
      jb["map"] = "data/" + name;
      jb["map_key"] = key;
      jb["splats"] = g.size();
    } else {
      warnings.push_back(map.string() + " is missing (run without save_maps?): no 3DGS map at f" + std::to_string(B));
    }
    const fs::path cov = r.dir / ("coverage_f" + std::to_string(B) + ".ply");
    if (fs::exists(cov)) {
      const PlyData ply = readPly(cov.string());
      jb["covered"] = base64Encode(packBits(ply.require("vertex", cov.string()).require("covered", cov.string()).values));
    }
    budgets.push_back(jb);
  }
  return budgets;
}

// One run of the page: what it is, its camera, trajectory, planning steps and budgets.
json runJson(const RunFiles& r, std::size_t i, int scene_index, const fs::path& data_dir, std::vector<std::string>& warnings) {
  json jr;
  jr["dir"] = fs::absolute(r.dir).string();
  jr["scene"] = r.metrics.scene;
  jr["method"] = r.metrics.method;
  jr["seed"] = r.metrics.seed;
  jr["scene_index"] = scene_index;
  const json c = r.config.contains("config") ? r.config["config"] : json::object();
  jr["camera"] = {{"width", c.value("width", 160)}, {"height", c.value("height", 120)}, {"hfov_deg", c.value("hfov_deg", 90.0)}};
  std::vector<float> traj;
  for (const auto& sp : readTumTrajectory((r.dir / "trajectory.txt").string())) {
    const Vec3f t = sp.T_W_C.translation();
    const Eigen::Quaternionf q(sp.T_W_C.linear());
    for (float v : {t.x(), t.y(), t.z(), q.x(), q.y(), q.z(), q.w()}) traj.push_back(v);
  }
  jr["trajectory"] = traj;
  jr["steps"] = stepsJson(r, i, data_dir, warnings);
  jr["budgets"] = budgetsJson(r, i, data_dir, warnings);
  return jr;
}

// The page's data script, the viewer script and index.html.
void writePage(const fs::path& dir, const json& page, const std::string& bundle) {
  writeFileAtomically((dir / "data" / "viewer_data.js").string(), "window.OCCAMVIEW_VIEWER = " + page.dump() + ";\n");
  fs::copy_file(bundle, dir / "viewer.js", fs::copy_options::overwrite_existing);
  writeFileAtomically((dir / "index.html").string(),
                      "<!doctype html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n"
                      "<title>OccamView episode viewer</title>\n"
                      "<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n"
                      "</head>\n<body>\n<div id=\"app\"></div>\n"
                      "<script src=\"data/viewer_data.js\"></script>\n"
                      "<script src=\"viewer.js\"></script>\n</body>\n</html>\n");
}

}  // namespace

ViewerSummary writeViewer(const std::vector<std::string>& runs, const std::string& out_dir, const ViewerOptions& o) {
  if (runs.empty()) throw ConfigError("view: no run directory given");
  const std::string bundle = viewerBundle(o);
  const fs::path target = fs::absolute(out_dir);
  checkViewerTarget(target, out_dir);
  // Read and check every run before anything is written.
  std::vector<RunFiles> rf;
  for (const auto& r : runs) rf.push_back(openRun(r, o));

  // Everything is written into a temporary sibling directory, then swapped into place.
  ViewerSummary sum;
  std::error_code ec;
  const fs::path parent = target.parent_path();
  fs::create_directories(parent, ec);
  if (ec) throw IoError("cannot create " + parent.string() + ": " + ec.message());
  std::random_device rd;
  const fs::path tmp = parent / (target.filename().string() + ".tmp-" + std::to_string(rd()));
  fs::create_directories(tmp / "data", ec);
  if (ec) throw IoError("cannot create " + tmp.string() + ": " + ec.message());
  try {
    json page;
    page["format"] = "occamview-viewer";
    page["version"] = 1;
    json scenes = json::array();
    std::map<std::string, int> scene_index;
    json jruns = json::array();
    for (std::size_t i = 0; i < rf.size(); ++i) {
      const RunFiles& r = rf[i];
      const std::string skey = r.scene_dir.empty() ? "run:" + r.dir.string() : fs::weakly_canonical(r.scene_dir).string();
      auto [it, fresh] = scene_index.try_emplace(skey, static_cast<int>(scenes.size()));
      if (fresh) scenes.push_back(sceneJson(r.scene_dir, r, o, sum.warnings));
      jruns.push_back(runJson(r, i, it->second, tmp / "data", sum.warnings));
    }
    page["runs"] = jruns;
    page["scenes"] = scenes;
    page["warnings"] = sum.warnings;
    writePage(tmp, page, bundle);
    for (const auto& e : fs::recursive_directory_iterator(tmp)) {
      if (!e.is_regular_file()) continue;
      sum.files.push_back(fs::relative(e.path(), tmp).string());
      sum.file_bytes.push_back(e.file_size());
      sum.bytes += e.file_size();
    }
    json marker = {{"format", "occamview-viewer"}, {"version", 1}, {"bytes", sum.bytes}};
    for (const auto& r : rf) marker["runs"].push_back(fs::absolute(r.dir).string());
    writeFileAtomically((tmp / kMarker).string(), marker.dump(1) + "\n");
    // Swap into place: an existing viewer is moved aside first and removed after.
    const fs::path old = parent / (target.filename().string() + ".old-" + std::to_string(rd()));
    const bool had = fs::exists(target);
    if (had) fs::rename(target, old);
    fs::rename(tmp, target);
    if (had) removeTree(old);
  } catch (const json::exception& e) {
    removeTree(tmp);
    throw FormatError("view: a run file has a field of the wrong type: " + std::string(e.what()));
  } catch (...) {
    removeTree(tmp);
    throw;
  }
  sum.index_html = (target / "index.html").string();
  return sum;
}

}  // namespace occamview
