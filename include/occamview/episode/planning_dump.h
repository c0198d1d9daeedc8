#pragma once
// Reading back what `occamview run --dump-planning DIR` wrote at one planning step
// (step_fTTTT_NN.json): everything an OccamView selection used, so the selection can be recomputed
// (`occamview select --dump`) or timed (bench/selection_bench) without the episode.

#include <string>
#include <vector>

#include "occamview/objects/object_memory.h"
#include "occamview/occupancy/occupancy_grid.h"
#include "occamview/selection/occamview_selector.h"

namespace occamview {

struct PlanningDump {
  OccupancyGrid grid;
  PinholeCamera camera;
  ObjectMemory memory;
  std::vector<Candidate> candidates;
  OccamViewConfig config;
  int frame = 0;
  std::size_t chosen = 0;  ///< the index the episode chose
  std::vector<double> ac;  ///< AC per candidate as the episode computed it (NaN: pruned, not computed)
  std::string method;      ///< the episode's selector, a registered one
};

/// Throws IoError / FormatError naming the file and the field.
PlanningDump loadPlanningDump(const std::string& path);

}  // namespace occamview
