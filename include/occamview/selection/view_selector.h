#pragma once
// The drop-in interface (ARCHITECTURE.md): a geometric NBV planner hands its scored candidates to a
// ViewSelector, which picks one. GeometricSelector is the backbone's own rule (argmax IG_geo).

#include <cstddef>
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
  double geo_gain = 0;  ///< backbone IG_geo(c)
};

struct SelectionContext {
  const OccupancyGrid& grid;
  const PinholeCamera& camera;             ///< the sensor camera
  const ObjectMemory* objects = nullptr;   ///< null when the episode keeps no object memory
  Pose current_T_W_C = Pose::Identity();
  int frame_index = 0;
};

enum class SelectionReason {
  kGeometric,       ///< argmax of the geometric gain
  kObjectCoverage,  ///< re-ranked by object coverage (OccamView)
  kFallback,        ///< OccamView fell back to the geometric choice
};
const char* toString(SelectionReason r);

struct Selection {
  std::size_t index = 0;  ///< into the candidate span
  SelectionReason reason = SelectionReason::kGeometric;
  /// Named scores of the chosen candidate for the planning log (e.g. {"geo", 0.12}).
  std::vector<std::pair<std::string, double>> scores;
  std::string note;  ///< e.g. the fallback reason
  std::vector<double> candidate_ac;   ///< OccamView: AC per candidate (empty when not computed)
  std::vector<std::size_t> floor_set; ///< OccamView: indices of C_floor (empty on fallback)
};

class ViewSelector {
 public:
  virtual ~ViewSelector() = default;
  /// `candidates` is non-empty and in the pool's key order; ties must break towards the lower
  /// index (never by a random draw).
  virtual Selection select(const SelectionContext& context, std::span<const Candidate> candidates) = 0;
  virtual std::string name() const = 0;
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
