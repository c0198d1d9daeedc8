#pragma once
// Why the geo-floor is as small as it is (used by the report): per
// planning step of an OccamView-style run, IG^_geo of the 2nd, 3rd and 5th best candidate
// relative to the best, split into the coverage-count ratio and the (1 − softmax(d)) distance
// factor of the backbone's IG_geo, and the floor's size.

#include <filesystem>
#include <string>
#include <vector>

#include "occamview/experiment/report.h"

namespace occamview {

struct FloorStep {
  int floor_size = 0;
  double ratio[3];        ///< IG^_geo of the 2nd, 3rd, 5th best (IG_geo / best IG_geo); NaN when absent
  double count_ratio[3];  ///< the same candidates' coverage counts over the best's
  std::string reason;     ///< the chosen candidate's selection reason
};

/// The steps of one planning.jsonl that ran a selection with a floor (a `selection` record with
/// `floor_size` and the `top_ig_geo` list), at frames t with t + 1 < max_budget (the steps a run
/// to that budget makes; an episode reused from a longer sweep planned on).
std::vector<FloorStep> readFloorSteps(const std::filesystem::path& planning_jsonl, int max_budget = 1 << 30);

struct FloorSummary {
  std::size_t steps = 0;
  double mean_floor = 0, share_floor_one = 0;
  double median_ratio[3], median_count_ratio[3];
  /// Median over steps where the 2nd best is below the best of log(distance factor) / log(ratio):
  /// the share of the gap between the best and the 2nd that the distance factor makes.
  double median_distance_share = 0;
};
FloorSummary summariseFloor(const std::vector<FloorStep>& steps);

/// A table row per method and a histogram of the 2nd/3rd/5th best IG^_geo per method, with τ.
void floorReport(const std::string& set, const std::vector<std::pair<std::string, std::vector<FloorStep>>>& by_method, double tau,
                 const std::filesystem::path& fig_dir, ReportSummary& sum);

}  // namespace occamview
