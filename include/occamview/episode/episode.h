#pragma once
// One frame-budgeted episode (docs/architecture.md, One episode): every pose the agent occupies yields one
// RGB-D frame; the occupancy grid and the 3DGS map update on the backbone schedule; when the pose
// queue is empty the candidate pool is scored by IG_geo, the selector picks a target, RRT plans to
// it and the smoother turns the path into poses. At each budget B the map is evaluated; the frame
// counter is the only clock, so the result at B is what a run stopped at B gives.

#include <atomic>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "occamview/episode/episode_config.h"
#include "occamview/episode/recording.h"
#include "occamview/eval/eval_cache.h"
#include "occamview/eval/metrics_json.h"
#include "occamview/objects/proxy_localisation.h"
#include "occamview/planning/path_planner.h"
#include "occamview/scene/scene.h"
#include "occamview/selection/view_selector.h"

namespace occamview {

/// Wall time per phase, seconds.
struct PhaseTimes {
  double render = 0, occupancy = 0, mapping = 0, info_gain = 0, planning = 0, evaluation = 0, output = 0, setup = 0;
  double candidates = 0;  ///< the pool's lattice sampling (CandidatePool::update) at planning steps
  double selection = 0;   ///< part of planning: detection, memory, proxies, AC, selection
  double detection = 0;   ///< part of selection: the detector and the memory update
  double detector = 0;    ///< part of detection: the detector's own run (boxes from a frame)
  /// Parts of selection (OccamView only; SelectionProfile): the proxies (eq. 6–8), the ray-free
  /// bounds of AC and the exact AC of the walked positions.
  double select_proxies = 0, select_bounds = 0, select_exact = 0;
  double planning_frame_mapping = 0;  ///< part of mapping: the grid + map updates of planning frames
  int planning_steps = 0;
  double total() const { return render + occupancy + mapping + candidates + info_gain + planning + evaluation + output + setup; }
};

/// One budget's snapshot: metrics.json's budget entry (eval/metrics_json.h).
using BudgetResult = BudgetRecord;

struct EpisodeProgress {
  int frame = 0, max_frames = 0;  ///< frames taken so far / the largest budget
  int last_budget = 0;            ///< largest budget evaluated so far (0: none)
  double elapsed_s = 0;
  std::size_t pool = 0, gaussians = 0;
  int stage = 0;
};

struct EpisodeResult {
  std::vector<BudgetResult> budgets;  ///< in increasing budget order, completed ones only
  PhaseTimes times;
  bool interrupted = false;
  int frames = 0;
  CacheOutcome eval_cache = CacheOutcome::kOff;  ///< how the evaluator's preparation was found
};

/// A view choice a planning step waits for (the caller-driven loop: Episode::start, then
/// Episode::step until Episode::done).
struct Decision {
  int frame = 0;                      ///< the frame whose planning step asks
  std::vector<Candidate> candidates;  ///< the scored pool: pose, IG_geo (geo_gain), pool key
  /// The episode's own selector's choice among them (what run() takes). When a chosen target
  /// proves unreachable it leaves the pool and the same frame asks again.
  Selection suggestion;
};

/// Builds the view selector a config's `method` names (selectorRegistry()).
std::unique_ptr<ViewSelector> makeSelector(const EpisodeConfig& config);
/// Builds the path planner a config's `planner` names (plannerRegistry()) over `grid`.
std::unique_ptr<PathPlanner> makePlanner(const EpisodeConfig& config, const OccupancyGrid& grid);
/// Builds the proxy localisation a config's `occamview.proxy_variant` names, with the scene's
/// ground-truth instance boxes (gt-box) and the episode seed (random-center).
std::unique_ptr<ProxyLocalisation> makeProxyLocalisation(const EpisodeConfig& config, const Scene& scene);
/// The detector an episode whose selector needs an object memory uses (detectorRegistry(): the
/// detector.type, the oracle's noise preset, the vocabulary Q). image_dir: where the external detector
/// writes its PNGs (empty: a temporary directory).
/// The detector on the view of `frame` at `detector_camera` (detector.resolution): the frame
/// itself when the sizes agree, else the same pose rendered by `sim` at that camera for the
/// detector alone. Boxes are returned in the frame's pixels. `render_s` adds the render time.
std::vector<Detection> detectAtResolution(Detector& detector, const Simulator& sim, const Frame& frame,
                                          const PinholeCamera& detector_camera, int frame_index, double* render_s = nullptr);
std::unique_ptr<Detector> makeDetector(const EpisodeConfig& config, const Scene& scene, const std::string& image_dir);

/// The metrics.json text of a run: scene, method, seed, whether it completed, one entry per budget.
std::string metricsJson(const std::string& scene, const std::string& method, std::uint64_t seed,
                        const std::vector<BudgetResult>& budgets, bool complete);

class Episode {
 public:
  /// `out_dir` receives the run files (created if needed; empty = write nothing). The scene must
  /// outlive the episode; `scene_dir` is recorded in config.json to rerun it.
  Episode(const Scene& scene, EpisodeConfig config, std::string out_dir, std::string scene_dir = {});
  /// The same with a selector of the caller's instead of the one `config.method` names (the Python
  /// API's selectors): its name() is the method in metrics.json and config.json's "selector".
  Episode(const Scene& scene, EpisodeConfig config, std::string out_dir, std::string scene_dir,
          std::unique_ptr<ViewSelector> selector);
  /// A replay (docs/replay.md): the frames come from `frames` in order, at their recorded poses and
  /// camera, instead of being rendered. The occupancy grid, the map, detection and the object
  /// memory run on them as in an episode, and at each of the source's planning frames the planning
  /// step runs (pool, IG_geo, the selector's choice, the path to it) and is recorded without moving
  /// the camera. The largest budget is cut to the source's length. `scene` gives the grid's bounds
  /// and, when it has geometry, the evaluation (no triangles: no metrics, the maps are still
  /// written). The oracle and a detector.resolution other than "sensor" need the simulator and
  /// are refused (ConfigError).
  Episode(const Scene& scene, EpisodeConfig config, std::string out_dir, std::string scene_dir,
          std::unique_ptr<FrameSource> frames);
  ~Episode();

  /// Also write every frame in the TUM RGB-D layout to `dir` (FrameExporter), so that a replay of
  /// it is the same computation as this episode's passive half. Before start().
  void setFrameExport(const std::string& dir);

  /// Where the evaluator's per-scene preparation is cached (eval_cache.h; default: enabled, in
  /// defaultCacheDir()). Results do not depend on it. Before start() (ConfigError after).
  void setCache(CacheOptions options);

  /// Called with every frame as soon as it is rendered (before the grid and map take it in).
  void setFrameObserver(std::function<void(const Frame&)> observer);
  /// Called after every detection update with its frame, frame index and boxes (sensor pixels).
  void setDetectionObserver(std::function<void(const Frame&, int, const std::vector<Detection>&)> observer);

  // The episode's state, for callers that look between frames (the progress callback, the frame
  // observer, a selector's select()); never while run() is busy elsewhere.
  const EpisodeConfig& config() const;  ///< as resolved (resolvedEpisodeConfig)
  const PinholeCamera& camera() const;
  const OccupancyGrid& grid() const;
  const GaussianMap& map() const;
  const ObjectMemory* objectMemory() const;          ///< null when the selector needs none
  const std::vector<Pose>& trajectory() const;       ///< every pose a frame was taken at, in order
  const std::vector<BudgetResult>& budgets() const;  ///< budgets evaluated so far
  const std::string& method() const;                 ///< the selector's name as metrics.json records it

  /// Runs to the largest budget: start(), then step(decision().suggestion.index) until done().
  /// `stop` (may be null) is polled once per frame: when it becomes true the run ends after the
  /// current frame; what completed budgets wrote stays intact. `progress` (may be empty) is called
  /// after every frame.
  EpisodeResult run(const std::atomic<bool>* stop = nullptr, const std::function<void(const EpisodeProgress&)>& progress = {});

  // The caller-driven loop (docs/episode.md, "Stepping an episode"): the caller makes every view
  // choice, and the episode stands still between calls, so everything above may be read then.
  /// Starts the episode (the evaluator; config.json when writing) and runs its frames until the
  /// first planning step asks for a decision, or to the end. Once per Episode (ConfigError after).
  void start(const std::atomic<bool>* stop = nullptr, std::function<void(const EpisodeProgress&)> progress = {});
  bool started() const;
  /// Whether the episode has ended (the largest budget, or `stop`): its files are written.
  bool done() const;
  /// The pending decision; ConfigError when none is (before start(), after the end).
  const Decision& decision() const;
  /// Goes to candidate `choice` of the pending decision and runs until the next decision or the end.
  /// The suggestion is recorded as the selector's (its reason, scores, diagnostics); any other choice
  /// with reason "external" and its IG_geo. ConfigError for an index out of range.
  void step(std::size_t choice);
  /// The result so far (budgets evaluated, frames, times once done()).
  const EpisodeResult& result() const;

 private:
  struct State;
  std::unique_ptr<State> s_;
};

/// The config an episode runs with and records in config.json: validated, its seed and thread count
/// pushed into every module, the floor levels taken from the scene when floor_levels_from_scene.
EpisodeConfig resolvedEpisodeConfig(const Scene& scene, EpisodeConfig config);

/// The scene's floors for floor-relative candidate heights: the distinct floor heights of its rooms
/// (the bounds' z-min when it has none).
std::vector<double> floorLevels(const Scene& scene);

/// Makes `dir` ready for a new run before anything is written (prepareOutputDir with the run's
/// kind): a missing path or an empty directory is fine; a run directory (its occamview-run.json
/// marker, written by run()) has its run files removed when `overwrite`, else is refused; a run
/// directory holding other files too, and anything else (a file, a directory of other files), is
/// refused with ConfigError and left as it is. Returns whether `dir` did not exist.
bool prepareRunDirectory(const std::string& dir, bool overwrite);

/// The project's git revision the binary was built from ("unknown" outside a checkout).
const char* gitRevision();

}  // namespace occamview
