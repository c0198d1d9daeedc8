#pragma once
// How well a detector finds the scene's objects (`occamview detect --score`): its boxes against
// ground-truth boxes read from the simulator's instance image, over a set of views. AP50 with
// label match (all-point interpolated), recall at fixed false positives per view, recall /
// precision at score thresholds, and recall per class.

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "occamview/core/frame.h"
#include "occamview/objects/detector.h"

namespace occamview {

struct GroundTruthBox {
  float x0 = 0, y0 = 0, x1 = 0, y1 = 0;  ///< [x0, x1) × [y0, y1), pixels of the instance image
  std::string label;                     ///< the scene class
  std::int32_t instance = -1;
  int area_px = 0;  ///< visible pixels
};

/// One box per instance with at least `min_area_px` visible pixels whose `eligible[id]` is set
/// (non-structural, in the vocabulary scored): the bounds of its pixels.
std::vector<GroundTruthBox> groundTruthBoxes(const InstanceImage& instance, const std::vector<std::string>& classes,
                                             const std::vector<std::uint8_t>& eligible, int min_area_px);

/// Intersection over union of two boxes.
double boxIou(float ax0, float ay0, float ax1, float ay1, float bx0, float by0, float bx1, float by1);

/// A detection label names a GT class when it equals it or is one of its COCO classes
/// (cocoClassesForQuery: "couch" names a "sofa").
bool labelMatches(const std::string& detection_label, const std::string& gt_class);

struct ScoredView {
  std::vector<GroundTruthBox> gt;
  std::vector<Detection> detections;
};

struct ThresholdRow {
  double score = 0;
  double recall = 0, precision = 0, false_positives_per_view = 0;
  std::size_t true_positives = 0, false_positives = 0;
};

struct DetectionScore {
  std::size_t views = 0, gt_boxes = 0, detections = 0;
  double ap50 = 0;  ///< NaN when there is no GT box
  /// Recall when at most this many false positives per view are allowed (highest threshold first).
  std::vector<std::pair<double, double>> recall_at_fp_per_view;
  std::vector<ThresholdRow> thresholds;
  /// Per GT class at the lowest score the detector returned: (found, total).
  std::map<std::string, std::pair<std::size_t, std::size_t>> per_class;
};

/// Greedy matching per view in descending score order (ties: view, then detection order): a
/// detection is a true positive when its best-IoU unmatched GT box of a matching label has IoU ≥
/// iou (0.5); every other detection is a false positive. `class_agnostic`: any label matches any
/// GT class (for class-agnostic sources such as `segments`; per_class still counts by GT class).
DetectionScore scoreDetections(const std::vector<ScoredView>& views,
                               const std::vector<double>& fp_per_view = {0.1, 0.25, 0.5, 1.0},
                               const std::vector<double>& score_thresholds = {0.2, 0.25, 0.3, 0.35, 0.4, 0.5, 0.6},
                               double iou = 0.5, bool class_agnostic = false);

}  // namespace occamview
