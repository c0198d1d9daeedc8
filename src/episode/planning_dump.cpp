#include "occamview/episode/planning_dump.h"

#include <limits>

#include <nlohmann/json.hpp>

#include "occamview/core/error.h"
#include "occamview/core/json_io.h"
#include "occamview/episode/episode_config.h"

namespace occamview {

namespace {

OccupancyGrid readGrid(const nlohmann::json& g, const std::string& file) {
  OccupancyGridConfig gc;
  gc.voxel_size_m = g.at("voxel_size").get<double>();
  OccupancyGrid grid(Vec3d(g.at("origin")[0].get<double>(), g.at("origin")[1].get<double>(), g.at("origin")[2].get<double>()),
                     Vec3i(g.at("dims")[0].get<int>(), g.at("dims")[1].get<int>(), g.at("dims")[2].get<int>()), gc);
  std::size_t i = 0;
  for (const auto& run : g.at("states_rle")) {
    const int state = run[0].get<int>();
    const auto n = run[1].get<std::size_t>();
    if (state < 0 || state > 3) throw FormatError(file + ": grid.states_rle: state " + std::to_string(state) + " is not 0..3");
    if (i + n > grid.numVoxels()) throw FormatError(file + ": grid.states_rle: more voxels than dims");
    for (std::size_t k = 0; k < n; ++k, ++i) grid.set(grid.fromLinear(i), static_cast<VoxelState>(state));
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
    const EpisodeConfig cfg = parseEpisodeConfig(nlohmann::json{{"occamview", j.at("config")}}.dump(), file + " config");
    PlanningDump d{readGrid(j.at("grid"), file), {}, ObjectMemory{}, {}, cfg.occamview, j.at("frame").get<int>(),
                   j.at("chosen").get<std::size_t>(), {}};
    for (const auto& v : j.at("ac")) d.ac.push_back(v.is_null() ? std::numeric_limits<double>::quiet_NaN() : v.get<double>());
    const auto& c = j.at("camera");
    d.camera = PinholeCamera{c.at("width").get<int>(), c.at("height").get<int>(), c.at("fx").get<float>(),
                             c.at("fy").get<float>(), c.at("cx").get<float>(), c.at("cy").get<float>()};
    std::vector<ObjectEntry> entries;
    for (const auto& o : j.at("objects")) {
      ObjectEntry e;
      e.label = o.at("label").get<std::string>();
      e.weight = o.at("weight").get<double>();
      for (std::size_t a = 0; a < 3; ++a) {
        e.centroid_W[static_cast<int>(a)] = o.at("centroid")[a].get<double>();
        e.extent_min_W[static_cast<int>(a)] = o.at("extent_min")[a].get<double>();
        e.extent_max_W[static_cast<int>(a)] = o.at("extent_max")[a].get<double>();
      }
      entries.push_back(e);
    }
    d.memory.setObjects(entries);
    for (const auto& cj : j.at("candidates")) {
      d.candidates.push_back({parsePoseTum(cj.at("pose_tum").get<std::string>(), file), cj.at("ig_geo").get<double>(),
                              cj.value("key", std::uint64_t{0})});
    }
    if (d.ac.size() != d.candidates.size() && !d.ac.empty()) {
      throw FormatError(file + ": ac: " + std::to_string(d.ac.size()) + " values for " + std::to_string(d.candidates.size()) + " candidates");
    }
    return d;
  } catch (const nlohmann::json::exception& e) {
    throw FormatError(file + ": not a planning dump: " + e.what());
  }
}

}  // namespace occamview
