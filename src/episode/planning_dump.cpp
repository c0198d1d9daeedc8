#include "occamview/episode/planning_dump.h"

#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>

#include "occamview/core/error.h"
#include "occamview/core/json_io.h"
#include "occamview/episode/episode_config.h"
#include "occamview/selection/selector_registry.h"

namespace occamview {

namespace {

/// j[key] as an array of exactly three numbers; FormatError naming the file and the field.
const nlohmann::json& three(const nlohmann::json& j, const char* key, const std::string& file, const std::string& where) {
  const auto& a = j.at(key);
  if (!a.is_array() || a.size() != 3 || !a[0].is_number() || !a[1].is_number() || !a[2].is_number()) {
    throw FormatError(file + ": " + where + key + ": " + a.dump() + " is not three numbers");
  }
  return a;
}

OccupancyGrid readGrid(const nlohmann::json& g, const std::string& file) {
  OccupancyGridConfig gc;
  gc.voxel_size_m = g.at("voxel_size").get<double>();
  if (!(gc.voxel_size_m > 0)) throw FormatError(file + ": grid.voxel_size: " + std::to_string(gc.voxel_size_m) + " is not > 0");
  const auto& o = three(g, "origin", file, "grid.");
  const auto& n = three(g, "dims", file, "grid.");
  for (int a = 0; a < 3; ++a) {
    if (!n[static_cast<std::size_t>(a)].is_number_integer() || n[static_cast<std::size_t>(a)].get<std::int64_t>() < 1 ||
        n[static_cast<std::size_t>(a)].get<std::int64_t>() > 4096) {
      throw FormatError(file + ": grid.dims: " + n.dump() + " are not three integers in 1..4096");
    }
  }
  OccupancyGrid grid(Vec3d(o[0].get<double>(), o[1].get<double>(), o[2].get<double>()),
                     Vec3i(n[0].get<int>(), n[1].get<int>(), n[2].get<int>()), gc);
  std::size_t i = 0;
  for (const auto& run : g.at("states_rle")) {
    const int state = run[0].get<int>();
    const auto count = run[1].get<std::size_t>();
    if (state < 0 || state > 3) throw FormatError(file + ": grid.states_rle: state " + std::to_string(state) + " is not 0..3");
    if (i + count > grid.numVoxels()) throw FormatError(file + ": grid.states_rle: more voxels than dims");
    for (std::size_t k = 0; k < count; ++k, ++i) grid.set(grid.fromLinear(i), static_cast<VoxelState>(state));
  }
  if (i != grid.numVoxels()) {
    throw FormatError(file + ": grid.states_rle: " + std::to_string(i) + " voxels, dims say " + std::to_string(grid.numVoxels()));
  }
  return grid;
}

}  // namespace

PlanningDump loadPlanningDump(const std::string& file) {
  const nlohmann::json j = readJsonFile(file);
  try {
    if (!j.is_object() || j.value("schema", "") != "occamview-planning-dump/1") {
      throw FormatError(file + ": schema: not \"occamview-planning-dump/1\" (is this a step_f*.json of run --dump-planning?)");
    }
    if (!j.at("method").is_string()) throw FormatError(file + ": method: not a string");
    const std::string method = j.at("method").get<std::string>();
    if (!selectorRegistry().contains(method)) {
      throw FormatError(file + ": method: '" + shownValue(method) + "' is not a known selector (" +
                        selectorRegistry().namesText() + ")");
    }
    const EpisodeConfig cfg = parseEpisodeConfig(nlohmann::json{{"occamview", j.at("config")}}.dump(), file + " config");
    PlanningDump d{readGrid(j.at("grid"), file),      {}, ObjectMemory{}, {}, cfg.occamview, j.at("frame").get<int>(),
                   j.at("chosen").get<std::size_t>(), {}, method};
    for (const auto& v : j.at("ac")) d.ac.push_back(v.is_null() ? std::numeric_limits<double>::quiet_NaN() : v.get<double>());
    const auto& c = j.at("camera");
    d.camera = PinholeCamera{c.at("width").get<int>(), c.at("height").get<int>(), c.at("fx").get<float>(),
                             c.at("fy").get<float>(),  c.at("cx").get<float>(),   c.at("cy").get<float>()};
    try {
      d.camera.validate(file + ": camera");
    } catch (const ConfigError& e) {
      throw FormatError(e.what());
    }
    std::vector<ObjectEntry> entries;
    for (const auto& o : j.at("objects")) {
      ObjectEntry e;
      e.label = o.at("label").get<std::string>();
      e.weight = o.at("weight").get<double>();
      const auto &c3 = three(o, "centroid", file, "objects[]."), &lo = three(o, "extent_min", file, "objects[]."),
                 &hi = three(o, "extent_max", file, "objects[].");
      for (std::size_t a = 0; a < 3; ++a) {
        e.centroid_W[static_cast<int>(a)] = c3[a].get<double>();
        e.extent_min_W[static_cast<int>(a)] = lo[a].get<double>();
        e.extent_max_W[static_cast<int>(a)] = hi[a].get<double>();
      }
      if (!e.centroid_W.allFinite() || !e.extent_min_W.allFinite() || !e.extent_max_W.allFinite() || !std::isfinite(e.weight)) {
        throw FormatError(file + ": objects[]: a centroid, extent or weight is not finite");
      }
      entries.push_back(e);
    }
    d.memory.setObjects(entries);
    for (const auto& cj : j.at("candidates")) {
      d.candidates.push_back({parsePoseTum(cj.at("pose_tum").get<std::string>(), file), cj.at("ig_geo").get<double>(),
                              cj.value("key", std::uint64_t{0})});
    }
    if (d.candidates.empty()) throw FormatError(file + ": candidates: none");
    if (d.chosen >= d.candidates.size())
      throw FormatError(file + ": chosen: " + std::to_string(d.chosen) + " is not a candidate index");
    if (d.ac.size() != d.candidates.size() && !d.ac.empty()) {
      throw FormatError(file + ": ac: " + std::to_string(d.ac.size()) + " values for " + std::to_string(d.candidates.size()) +
                        " candidates");
    }
    return d;
  } catch (const nlohmann::json::exception& e) {
    throw FormatError(file + ": not a planning dump: " + e.what());
  }
}

}  // namespace occamview
