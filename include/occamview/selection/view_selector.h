#pragma once
// The drop-in interface (docs/architecture.md): a geometric NBV planner hands its scored candidates to a
// ViewSelector, which picks one. GeometricSelector is the backbone's own rule (argmax IG_geo).

#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "occamview/core/camera.h"
#include "occamview/core/pose.h"
#include "occamview/occupancy/occupancy_grid.h"

namespace occamview {

class ObjectMemory;  // objects module (OccamView); geometric selection does not read it

struct Candidate {
  Pose T_W_C = Pose::Identity();
  double geo_gain = 0;    ///< backbone IG_geo(c)
  std::uint64_t key = 0;  ///< the candidate pool's key (lattice voxel and view); the span is in key order
};

struct SelectionContext {
  const OccupancyGrid& grid;
  const PinholeCamera& camera;            ///< the sensor camera
  const ObjectMemory* objects = nullptr;  ///< null when the episode keeps no object memory
  Pose current_T_W_C = Pose::Identity();
  int frame_index = 0;
};

enum class SelectionReason {
  kGeometric,       ///< argmax of the geometric gain
  kObjectCoverage,  ///< re-ranked by object coverage (OccamView)
  kFallback,        ///< OccamView fell back to the geometric choice
  kRandom,          ///< a uniform draw (the `random` baseline)
  kNearest,         ///< the closest candidate (the `nearest` baseline)
  kExternal,        ///< chosen outside the library's selectors (the Python API's step-wise control)
};
const char* toString(SelectionReason r);

struct Selection {
  std::size_t index = 0;  ///< into the candidate span
  SelectionReason reason = SelectionReason::kGeometric;
  /// Named scores of the chosen candidate for the planning log (e.g. {"geo", 0.12}).
  std::vector<std::pair<std::string, double>> scores;
  std::string note;  ///< e.g. the fallback reason
};

/// One object's part of the chosen view's AC (eq. 9): the proxy voxels of U_j it credits.
struct ObjectCredit {
  std::size_t object = 0;  ///< index into the selection memory's objects()
  long voxels = 0;
  double ac = 0;  ///< w_j · voxels
};

/// What a selector found out about the whole candidate set beyond its choice (OccamView, ac-only).
/// The selector keeps the record of its last select(); the planning log, the planning dumps and the
/// viewer's planning_scene.jsonl serialise it.
struct SelectionDiagnostics {
  std::vector<double> candidate_ac;    ///< AC per candidate (NaN where pruning left it out); empty: none
  std::vector<std::size_t> floor_set;  ///< indices of C_floor (empty on fallback)
  /// The chosen view's AC by object, objects it credits only (empty on fallback and where AC = 0).
  std::vector<ObjectCredit> chosen_credit;
};

/// Wall time of select()'s parts, summed over calls (for benchmarks and timings.json; outputs do
/// not depend on it). Selectors fill what they have.
struct SelectionProfile {
  double hash_s = 0;     ///< the per-step cache key (grid revision and memory)
  double proxies_s = 0;  ///< eq. 6–8
  double bounds_s = 0;   ///< the ray-free upper bounds of AC
  double exact_s = 0;    ///< the exact AC at the walked positions (rays)
  double total_s = 0;
  int calls = 0;
};

class ViewSelector {
 public:
  virtual ~ViewSelector() = default;
  /// `candidates` is non-empty and in the pool's key order; ties must break towards the lower
  /// index (a selector that draws at random draws from its own seeded stream).
  virtual Selection select(const SelectionContext& context, std::span<const Candidate> candidates) = 0;
  virtual std::string name() const = 0;
  /// Whether select() reads context.objects: the episode then runs a detector and keeps an
  /// object memory (and pays for it); otherwise context.objects is null.
  virtual bool needsObjectMemory() const { return false; }
  /// Accumulate the time of select()'s parts into `profile` (nullptr: off). Default: nothing to time.
  virtual void setProfile(SelectionProfile* /*profile*/) {}
  /// The diagnostics of the last select(), valid until the next call. Default: an empty record.
  virtual const SelectionDiagnostics& diagnostics() const;
};

/// argmax geo_gain, ties by the lowest index (= lowest pool key).
class GeometricSelector : public ViewSelector {
 public:
  Selection select(const SelectionContext& context, std::span<const Candidate> candidates) override;
  std::string name() const override { return "geometric"; }
};

/// The index of the largest geo_gain, lowest index among equals. Throws ConfigError when empty.
std::size_t argmaxGeoGain(std::span<const Candidate> candidates);

}  // namespace occamview
