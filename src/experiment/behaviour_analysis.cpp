#include "occamview/experiment/behaviour_analysis.h"

#include <algorithm>
#include <map>
#include <nlohmann/json.hpp>
#include <set>

#include "figures.h"
#include "occamview/core/json_io.h"
#include "occamview/core/trajectory_io.h"

namespace occamview {

namespace fs = std::filesystem;
using json = nlohmann::json;

std::vector<double> sceneLevels(const fs::path& scene_dir) {
  if (!fs::exists(scene_dir / "scene.json")) return {0.0};
  const json s = readJsonFile((scene_dir / "scene.json").string());
  std::vector<double> z;
  if (s.contains("rooms"))
    for (const auto& r : s["rooms"]) z.push_back(r.value("floor_z_m", 0.0));
  std::sort(z.begin(), z.end());
  std::vector<double> levels;
  for (double v : z)
    if (levels.empty() || v - levels.back() > 0.01) levels.push_back(v);
  if (levels.empty()) levels.push_back(s.contains("bounds_min") ? s["bounds_min"][2].get<double>() : 0.0);
  return levels;
}

EpisodeBehaviour readBehaviour(const fs::path& run_dir, const std::vector<double>& levels, int budget) {
  EpisodeBehaviour b;
  b.level_frames.assign(levels.size(), 0);
  const auto traj = readTumTrajectory((run_dir / "trajectory.txt").string());
  for (std::size_t i = 0; i < traj.size() && static_cast<int>(i) < budget; ++i) {
    const double z = traj[i].T_W_C.translation().z();
    std::size_t l = 0;
    while (l + 1 < levels.size() && levels[l + 1] < z) ++l;
    ++b.level_frames[l];
    ++b.frames;
  }
  const auto plan = readJsonLines((run_dir / "planning.jsonl").string());
  for (std::size_t k = 0; k < plan.size(); ++k) {
    const json& p = plan[k];
    if (p.value("frame", 0) >= budget) continue;
    ++b.steps;
    const std::string status = p.value("status", "");
    if (status == "planned") {
      ++b.planned;
      b.path_frames += p.value("path_frames", 0);
    } else if (status == "look_around") {
      ++b.look_arounds;
      b.look_around_frames += p.value("look_around_frames", 0);
    }
    if (status != "planned" || !p.contains("selection") || !p["selection"].contains("floor_size")) continue;
    ++b.floor_steps;
    b.floor_sum += p["selection"]["floor_size"].get<double>();
    // Proxies in view, over the steps with a choice to make (|C_floor| >= 2): the selection did not
    // fall back, i.e. some floor candidate's AC was > 0 (zero_coverage otherwise). Reasons, unlike
    // the logged ACs, are the same with and without occamview.prune.
    if (p["selection"]["floor_size"].get<double>() >= 2) {
      ++b.choice_steps;
      b.proxy_steps += p.contains("chosen") && p["chosen"].value("reason", std::string()) != "fallback";
    }
  }
  return b;
}

void behaviourReport(const std::string& set, const std::vector<BehaviourInput>& episodes, int budget, ReportSummary& sum) {
  using figures::f2;
  std::map<std::pair<std::string, std::string>, std::vector<EpisodeBehaviour>> groups;
  std::map<std::pair<std::string, std::string>, std::size_t> nlevels;
  std::vector<std::pair<std::string, std::string>> order;
  std::map<fs::path, std::vector<double>> levels_of;
  for (const auto& e : episodes) {
    if (!levels_of.count(e.scene_dir)) levels_of[e.scene_dir] = sceneLevels(e.scene_dir);
    const auto key = std::make_pair(e.scene, e.method);
    if (!groups.count(key)) order.push_back(key);
    groups[key].push_back(readBehaviour(e.dir, levels_of[e.scene_dir], budget));
    nlevels[key] = levels_of[e.scene_dir].size();
  }
  Table t{"behaviour_" + set,
          set + " at f" + std::to_string(budget) +
              ": what the frames went to, per scene and method (mean over seeds). "
              "Proxies in view: of the planning steps with |C_floor| >= 2, the share where some floor candidate saw proxy voxels "
              "(AC > 0: the selection did not fall back). "
              "Frames per level: lowest level first.",
          {"scene", "method", "steps", "planned", "look-arounds", "frames / path", "look-around frames (%)", "mean |C_floor|",
           "proxies in view (%)", "levels visited", "frames per level (%)"},
          {}};
  for (const auto& key : order) {
    const auto& g = groups[key];
    const double n = static_cast<double>(g.size());
    double steps = 0, planned = 0, looks = 0, path = 0, look_frames = 0, frames = 0, floor_sum = 0, floor_n = 0, proxy = 0,
           choice = 0, visited = 0;
    std::vector<double> per_level(nlevels[key], 0.0);
    for (const auto& b : g) {
      steps += b.steps;
      planned += b.planned;
      looks += b.look_arounds;
      path += b.path_frames;
      look_frames += b.look_around_frames;
      frames += b.frames;
      floor_sum += b.floor_sum;
      floor_n += b.floor_steps;
      proxy += b.proxy_steps;
      choice += b.choice_steps;
      for (std::size_t l = 0; l < b.level_frames.size(); ++l) {
        per_level[l] += b.level_frames[l];
        visited += b.level_frames[l] >= 5;  // a level counts as visited from five frames on
      }
    }
    std::string levels;
    for (std::size_t l = 0; l < per_level.size(); ++l)
      levels += (l ? " / " : "") + f2(frames > 0 ? 100.0 * per_level[l] / frames : 0.0);
    t.rows.push_back({key.first, key.second, f2(steps / n), f2(planned / n), f2(looks / n),
                      planned > 0 ? f2(path / planned) : "-", frames > 0 ? f2(100.0 * look_frames / frames) : "-",
                      floor_n > 0 ? f2(floor_sum / floor_n) : "-", choice > 0 ? f2(100.0 * proxy / choice) : "-",
                      f2(visited / n) + " of " + std::to_string(per_level.size()), levels});
  }
  if (!t.rows.empty()) sum.tables.push_back(t);
}

}  // namespace occamview
