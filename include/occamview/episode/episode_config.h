#pragma once
// Everything one episode needs besides the scene: method, budgets, seed, and the configs of every
// module. Read from YAML (every field optional, each with the documented default below), written
// back whole as JSON into the run directory so the run can be repeated.

#include <cstdint>
#include <string>
#include <vector>

#include "occamview/eval/evaluator.h"
#include "occamview/nbv/candidate_pool.h"
#include "occamview/nbv/info_gain.h"
#include "occamview/objects/detector.h"
#include "occamview/objects/detector_registry.h"
#include "occamview/objects/object_memory.h"
#include "occamview/occupancy/occupancy_grid.h"
#include "occamview/planning/rrt_planner.h"
#include "occamview/planning/trajectory_smoother.h"
#include "occamview/selection/occamview_selector.h"
#include "occamview/sim/simulator.h"
#include "occamview/splat/mapper.h"

namespace occamview {

/// The largest frame budget an episode accepts: 500× the paper's largest (200). An episode keeps
/// every pose and keyframe, so a budget mistyped as 2147483647 would run until memory ran out.
constexpr int kMaxBudget = 100000;

struct EpisodeConfig {
  std::string method = "geometric";                    ///< view selector (selectorRegistry(): geometric, occamview, …)
  std::string planner = "rrt";                         ///< path planner (plannerRegistry(): rrt, astar)
  std::vector<int> budgets = {40, 80, 120, 160, 200};  ///< frames; the run goes to the largest
  std::uint64_t seed = 0;                              ///< drives every random choice of the run
  int num_threads = 0;                                 ///< OpenMP threads for every module; 0 = default
  // Sensor (docs/backbone.md §1 deviation: the ActiveGAMER field of view at a quarter resolution).
  int width = 300, height = 170;
  double hfov_deg = 90.0;
  int supersample = 2;  ///< sim.supersample: colour rays per pixel per axis (SimulatorConfig)
  // Schedules (docs/backbone.md §2).
  int mapping_every = 5;            ///< map + grid update at frame 0, at (t+1) % this == 0, at planning frames
  int keyframe_every = 5;           ///< keyframe every this many frames (never a planning frame but frame 0)
  int post_refine_iterations = 60;  ///< per frame once the last stage's pool is empty (ActiveGAMER)
  /// Deviation (reliability): before the pool counts as dry, turn in place by look_around_deg up to
  /// look_around_turns times in a row (frame 0 may see no free lattice voxel at all).
  int look_around_turns = 4;
  double look_around_deg = 90.0;
  // Outputs.
  bool save_maps = true;    ///< map_fB.ply per budget
  bool save_labels = true;  ///< coverage_fB.ply per budget (GT points, covered / missing)
  OccupancyGridConfig grid;
  MapperConfig mapper;
  CandidatePoolConfig candidates;
  bool floor_levels_from_scene = true;  ///< fill candidates.floor_levels_z_m from the scene's rooms
  InfoGainConfig info_gain;
  /// Analysis only: at each planning step also render IG at these downscales for the same pool and
  /// map, and log the geo-floor each would give (planning.jsonl `ig_resolution`); the episode uses
  /// info_gain.downscale alone.
  std::vector<int> compare_ig_downscales;
  RrtConfig rrt;
  SmootherConfig smoother;
  EvalConfig eval;
  // OccamView (paper eq. 3–15); used when method = occamview.
  // Detection schedule (eq. 3; the paper: "every K newly acquired RGB-D frames"): detect on frame 0
  // and then on every frame that comes K frames after the last detection, on paths and at planning
  // steps alike. Selection happens at planning steps, on the memory as it is then.
  // detect_first_frame = detect_along_path = false is the earlier rule (planning steps only, once K
  // frames arrived; the first planning step runs with an empty memory).
  int detection_every = 10;        ///< K of eq. 3
  bool detect_first_frame = true;  ///< detect on frame 0, before the first planning step
  bool detect_along_path = true;   ///< also detect along paths (false: at planning steps only)
  /// Size of the frames the detector sees: "sensor" (the episode's colour frame) or "WxH", a
  /// colour image rendered for the detector only at the same pose and field of view (the paper's
  /// camera is 1200x680); the mapper keeps its frames.
  std::string detector_resolution = "sensor";
  /// Oracle only: all (every non-structural class) | coco (only classes a COCO detector can name,
  /// the ONNX detectors' mapping): a perfect detector with COCO's vocabulary.
  std::string detector_vocabulary = "all";
  std::string detector_type = "oracle";     ///< detectorRegistry(): oracle | yolox | external
  std::string detector_noise = "none";      ///< oracle noise: none | realistic | custom (the detector.* noise fields)
  std::string detector_model;               ///< ONNX detectors: the model file (required for them)
  std::string detector_command;             ///< external: the command (run by /bin/sh -c)
  double detector_timeout_s = 10.0;         ///< external: a reply slower than this counts as no detections
  std::vector<std::string> queries;         ///< the vocabulary Q (empty: every non-structural class the detector knows)
  std::vector<std::string> detector_union;  ///< union: the detectors it combines (each with these detector.* settings)
  SegmentsConfig segments;                  ///< segments: detector.segments.*
  std::string proxy_variant = "detected";   ///< proxyLocalisationRegistry(): detected | random-center | gt-box
  std::string dump_planning_dir;            ///< non-empty: one self-contained JSON per planning step here
  OracleDetectorConfig detector;
  ObjectMemoryConfig memory;
  OccamViewConfig occamview;

  int maxBudget() const;
  PinholeCamera camera() const;
  /// The simulator of the episode: its camera, sim.supersample and num_threads.
  SimulatorConfig simulatorConfig() const;
  /// detector.resolution as a camera (the sensor's camera for "sensor"); same field of view.
  PinholeCamera detectorCamera() const;
  /// Throws ConfigError naming the field and value.
  void validate() const;
};

/// Reads a YAML config; fields not in the file keep their defaults. Unknown keys and values of the
/// wrong type are errors naming the file, the key and the value.
EpisodeConfig loadEpisodeConfig(const std::string& path, EpisodeConfig base = {});
/// Applies YAML text on top of `base` (`what` names the source in errors).
EpisodeConfig parseEpisodeConfig(const std::string& yaml_text, const std::string& what, EpisodeConfig base = {});
/// Throws FormatError naming `what`, the line and the key when a map of the YAML text sets a key
/// twice (YAML parsers keep one of them silently). Every YAML file the project reads is checked.
void rejectDuplicateYamlKeys(const std::string& yaml_text, const std::string& what);
/// Applies one `key=value` setting (the CLI's --set: dotted keys name sections, the value is YAML)
/// on top of `base`; errors name the setting.
EpisodeConfig applySetting(const std::string& key_value, EpisodeConfig base);
/// The whole config as JSON text (every field, dotted sections as objects).
std::string episodeConfigJson(const EpisodeConfig& c);
/// The whole config as commented YAML: every field with its value and its meaning (the reference
/// of `occamview run --print-config` and the README).
std::string episodeConfigYaml(const EpisodeConfig& c);

/// The detector.* settings (and the seed) as a detector is set up from them; the episode adds the
/// scene's instance table and the frame directory (makeDetector). Config validation hands it to
/// the detector's own check (Registry::validate).
DetectorSetup detectorSetup(const EpisodeConfig& config);
/// memory.* with η_det (detector.score_threshold) filled in: the episode's object memory settings.
ObjectMemoryConfig objectMemoryConfig(const EpisodeConfig& config);

}  // namespace occamview
