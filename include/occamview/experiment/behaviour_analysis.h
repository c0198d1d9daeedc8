#pragma once
// What an episode did with its frames (used by the report): planning steps, frames spent on paths
// and on look-arounds, the geo-floor, how often the object proxies were in view of a candidate,
// and where the agent went, level by level.

#include <filesystem>
#include <string>
#include <vector>

#include "occamview/experiment/report.h"

namespace occamview {

struct EpisodeBehaviour {
  int frames = 0;                 ///< trajectory frames up to the budget
  int steps = 0;                  ///< planning steps at frames < budget
  int planned = 0;                ///< of them, the ones that planned a path
  int look_arounds = 0;           ///< the ones that turned in place (an empty pool)
  int path_frames = 0;            ///< frames of the planned paths
  int look_around_frames = 0;     ///< frames of the look-around turns
  int floor_steps = 0;            ///< planned steps with a geo-floor (selectors that have one)
  double floor_sum = 0;           ///< their |C_floor|, summed
  int choice_steps = 0;           ///< floor steps with |C_floor| >= 2 (a choice to make)
  int proxy_steps = 0;            ///< of them, the ones where some floor candidate's AC > 0 (no fallback)
  std::vector<int> level_frames;  ///< frames per level, lowest first (levels: the rooms' floor heights)
};

/// The levels of a scene: the distinct floor heights of its rooms (metres, ascending; 1 cm apart
/// at least). One level at the bounds' bottom when it has no rooms.
std::vector<double> sceneLevels(const std::filesystem::path& scene_dir);

/// Reads a run directory's planning.jsonl and trajectory.txt up to `budget` frames. A frame is on
/// the highest level whose floor lies below the camera.
EpisodeBehaviour readBehaviour(const std::filesystem::path& run_dir, const std::vector<double>& levels, int budget);

/// One row per (scene, method) at `budget`, averaged over seeds. `episodes` pairs a scene name
/// and a method with each run directory.
struct BehaviourInput {
  std::string scene, method;
  std::filesystem::path dir, scene_dir;
};
void behaviourReport(const std::string& set, const std::vector<BehaviourInput>& episodes, int budget, ReportSummary& sum);

}  // namespace occamview
