#pragma once
// The run directory's files other than the frame loop's own (docs/episode.md): timings.json, the
// end-of-run PLYs and PNGs, objects.json and proxies.ply, one planning log line per planning step,
// one planning_scene.jsonl line per planned step, and the --dump-planning files. Each writer takes
// what it writes as arguments; none reads the episode's state.

#include <cstdint>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "occamview/episode/episode.h"
#include "occamview/nbv/candidate_pool.h"
#include "occamview/objects/object_memory.h"
#include "occamview/occupancy/occupancy_grid.h"
#include "occamview/selection/view_selector.h"

namespace occamview {

/// One run of the detector (eq. 3) as the planning log records it.
struct DetectionRecord {
  int frame = 0;
  std::size_t detections = 0;  ///< boxes the detector returned
  int used = 0;                ///< boxes the memory took in (ObjectMemory::update)
  std::vector<std::string> errors;
};

/// The candidate a planned step went to, with the path to it.
struct ChosenRecord {
  PoolCandidate target;
  double ig_geo = 0;
  SelectionReason reason = SelectionReason::kGeometric;
  std::vector<std::pair<std::string, double>> scores;  ///< Selection::scores
  std::string fallback;                                ///< Selection::note
  bool changed_choice = false;                         ///< chosen ≠ argmax IG_geo
  std::uint64_t geometric_choice_key = 0;
  struct Top {
    std::uint64_t key = 0;
    double ig_geo = 0, ig = 0;
    std::optional<double> ac;  ///< where the selector computed it
  };
  std::vector<Top> top_ig_geo;  ///< the five best by IG_geo (ties by pool order)
  double path_length_m = 0;
  std::size_t path_frames = 0;
  int rrt_iterations = 0;
  /// The chosen view's AC by memory object (SelectionDiagnostics::chosen_credit with the object's
  /// label and scene instances); empty where the selector gave none.
  struct Credit {
    std::size_t object = 0;
    std::string label;
    std::vector<std::int32_t> instances;
    long voxels = 0;
    double ac = 0;
  };
  std::vector<Credit> credit;
};

/// One planning step: what was detected, how the pool looked, where the agent went (or why not).
/// One line of planning.jsonl (planningLogLine).
struct PlanStepRecord {
  int frame = 0;
  std::optional<DetectionRecord> detection;      ///< at this step's frame
  std::vector<DetectionRecord> path_detections;  ///< along the path since the last step
  std::optional<std::size_t> objects;            ///< the memory's size (when there is a memory)
  nlohmann::json ig_resolution;                  ///< info_gain.compare_downscales analysis (null: off)
  std::optional<ChosenRecord> chosen;            ///< status "planned"
  int stage = 0;
  std::size_t pool_added = 0, pool_size = 0;
  int unreachable_dropped = 0;
  std::string status;  ///< planned | look_around | start_blocked | dry
  std::optional<int> look_around_frames;
  std::optional<int> post_refine_iterations;
};

std::string planningLogLine(const PlanStepRecord& record);

/// The chosen record's top_ig_geo: the five largest IG_geo of `cands` (ties by index), with IG and,
/// where `ac` has it (not NaN), AC.
std::vector<ChosenRecord::Top> topByGeoGain(const std::vector<Candidate>& cands, const std::vector<std::uint64_t>& keys,
                                            const std::vector<double>& igs, const std::vector<double>& ac);

/// timings.json: every phase of `times`, the selection profile's parts, the total and the threads.
std::string timingsJson(const PhaseTimes& times, const SelectionProfile& profile, int threads,
                        CacheOutcome eval_cache = CacheOutcome::kOff);

/// The objects of a memory as objects.json and the planning dumps list them.
nlohmann::json memoryJson(const ObjectMemory& memory);

/// The end of a run: occupancy_slice.png and occupancy_top.png (at the start height),
/// trajectory.ply (every frame's pose), candidates.ply (the pool left, with IG), targets.ply (the
/// chosen views in order).
void writeEndOfRunFiles(const std::string& dir, const Scene& scene, const OccupancyGrid& grid,
                        const std::vector<Pose>& trajectory, const CandidatePool& pool,
                        const std::vector<std::pair<Vec3f, Vec3f>>& targets);

/// objects.json (the memory and, when the proxy variant replaces it, the selection's memory),
/// proxies.ply (proxy voxels and box edges) and occupancy_proxies.png.
void writeObjectFiles(const std::string& dir, const Scene& scene, const OccupancyGrid& grid, const ObjectMemory& memory,
                      const ObjectMemory& selection_memory, int detections_run, const std::string& proxy_variant,
                      const ProxyConfig& proxy);

/// What a planned selection saw, for planning_scene.jsonl and for a planning dump.
struct SelectionView {
  int frame = 0;
  const std::vector<Candidate>& cands;
  const std::vector<std::uint64_t>& keys;
  const Selection& selection;
  const SelectionDiagnostics& diagnostics;
  const ObjectMemory* memory;  ///< the selection memory (null without one)
  const OccupancyGrid& grid;
  const ProxyConfig& proxy;
};

/// One line of planning_scene.jsonl: planning step `step`'s pool with poses, IG_geo and AC, the
/// floor, both choices, the memory's boxes and proxy voxels, the grid layer at the chosen height.
std::string planningSceneLine(int step, const SelectionView& view);

/// One --dump-planning file (schema occamview-planning-dump/1, docs/method.md): everything
/// `occamview select` needs to redo the selection.
std::string planningDumpJson(const SelectionView& view, const PinholeCamera& camera, const std::string& method,
                             const nlohmann::json& occamview_config);

}  // namespace occamview
