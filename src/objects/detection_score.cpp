#include "occamview/objects/detection_score.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

#include "occamview/objects/onnx_detector.h"

namespace occamview {

std::vector<GroundTruthBox> groundTruthBoxes(const InstanceImage& instance, const std::vector<std::string>& classes,
                                             const std::vector<std::uint8_t>& eligible, int min_area_px) {
  struct Acc {
    int x0 = std::numeric_limits<int>::max(), y0 = std::numeric_limits<int>::max(), x1 = -1, y1 = -1, area = 0;
  };
  std::map<std::int32_t, Acc> acc;
  for (int y = 0; y < instance.height(); ++y) {
    for (int x = 0; x < instance.width(); ++x) {
      const std::int32_t id = instance.at(x, y);
      if (id < 0 || static_cast<std::size_t>(id) >= classes.size() || !eligible[static_cast<std::size_t>(id)]) continue;
      Acc& a = acc[id];
      a.x0 = std::min(a.x0, x);
      a.y0 = std::min(a.y0, y);
      a.x1 = std::max(a.x1, x);
      a.y1 = std::max(a.y1, y);
      ++a.area;
    }
  }
  std::vector<GroundTruthBox> out;
  for (const auto& [id, a] : acc) {
    if (a.area < min_area_px) continue;
    GroundTruthBox b;
    b.x0 = static_cast<float>(a.x0);
    b.y0 = static_cast<float>(a.y0);
    b.x1 = static_cast<float>(a.x1 + 1);
    b.y1 = static_cast<float>(a.y1 + 1);
    b.label = classes[static_cast<std::size_t>(id)];
    b.instance = id;
    b.area_px = a.area;
    out.push_back(b);
  }
  return out;
}

double boxIou(float ax0, float ay0, float ax1, float ay1, float bx0, float by0, float bx1, float by1) {
  const double iw = std::max(0.f, std::min(ax1, bx1) - std::max(ax0, bx0));
  const double ih = std::max(0.f, std::min(ay1, by1) - std::max(ay0, by0));
  const double inter = iw * ih;
  const double uni = static_cast<double>(ax1 - ax0) * (ay1 - ay0) + static_cast<double>(bx1 - bx0) * (by1 - by0) - inter;
  return uni > 0 ? inter / uni : 0.0;
}

bool labelMatches(const std::string& detection_label, const std::string& gt_class) {
  if (detection_label == gt_class) return true;
  const auto coco = cocoClassesForQuery(gt_class);
  return std::find(coco.begin(), coco.end(), detection_label) != coco.end();
}

DetectionScore scoreDetections(const std::vector<ScoredView>& views, const std::vector<double>& fp_per_view,
                               const std::vector<double>& score_thresholds, double iou, bool class_agnostic) {
  DetectionScore s;
  s.views = views.size();
  struct Ref {
    float score;
    std::size_t view, det;
  };
  std::vector<Ref> order;
  for (std::size_t v = 0; v < views.size(); ++v) {
    s.gt_boxes += views[v].gt.size();
    for (std::size_t d = 0; d < views[v].detections.size(); ++d) order.push_back({views[v].detections[d].score, v, d});
    for (const auto& g : views[v].gt) ++s.per_class[g.label].second;
  }
  s.detections = order.size();
  std::stable_sort(order.begin(), order.end(), [](const Ref& a, const Ref& b) { return a.score > b.score; });
  std::vector<std::vector<std::uint8_t>> taken(views.size());
  for (std::size_t v = 0; v < views.size(); ++v) taken[v].assign(views[v].gt.size(), 0);
  std::vector<std::uint8_t> tp(order.size(), 0);
  for (std::size_t k = 0; k < order.size(); ++k) {
    const auto& view = views[order[k].view];
    const Detection& d = view.detections[order[k].det];
    double best = iou;
    std::size_t hit = view.gt.size();
    for (std::size_t g = 0; g < view.gt.size(); ++g) {
      if (taken[order[k].view][g] || (!class_agnostic && !labelMatches(d.label, view.gt[g].label))) continue;
      const auto& b = view.gt[g];
      const double o = boxIou(d.x0, d.y0, d.x1, d.y1, b.x0, b.y0, b.x1, b.y1);
      if (o >= best) {
        best = o;
        hit = g;
      }
    }
    if (hit < view.gt.size()) {
      taken[order[k].view][hit] = 1;
      tp[k] = 1;
      ++s.per_class[view.gt[hit].label].first;
    }
  }
  // Precision–recall over the ranked list; AP = area under the monotone (all-point) envelope.
  const double n_gt = static_cast<double>(s.gt_boxes), n_views = static_cast<double>(std::max<std::size_t>(views.size(), 1));
  std::vector<double> rec(order.size()), prec(order.size());
  std::size_t ctp = 0, cfp = 0;
  for (std::size_t k = 0; k < order.size(); ++k) {
    ctp += tp[k];
    cfp += !tp[k];
    rec[k] = n_gt > 0 ? ctp / n_gt : 0.0;
    prec[k] = static_cast<double>(ctp) / static_cast<double>(ctp + cfp);
  }
  if (s.gt_boxes == 0) {
    s.ap50 = std::numeric_limits<double>::quiet_NaN();
  } else {
    double ap = 0, prev_r = 0, env = 0;
    std::vector<double> envelope(order.size());
    for (std::size_t k = order.size(); k-- > 0;) envelope[k] = env = std::max(env, prec[k]);
    for (std::size_t k = 0; k < order.size(); ++k) {
      ap += (rec[k] - prev_r) * envelope[k];
      prev_r = rec[k];
    }
    s.ap50 = ap;
  }
  for (double f : fp_per_view) {
    // The longest prefix of the ranking with at most f · views false positives.
    const double allowed = f * n_views;
    double r = 0;
    std::size_t fp = 0, t = 0;
    for (std::size_t k = 0; k < order.size(); ++k) {
      if (!tp[k] && static_cast<double>(fp + 1) > allowed + 1e-9) break;
      fp += !tp[k];
      t += tp[k];
      r = n_gt > 0 ? t / n_gt : 0.0;
    }
    s.recall_at_fp_per_view.emplace_back(f, r);
  }
  for (double th : score_thresholds) {
    ThresholdRow row;
    row.score = th;
    for (std::size_t k = 0; k < order.size() && order[k].score >= th; ++k) {
      row.true_positives += tp[k];
      row.false_positives += !tp[k];
    }
    row.recall = n_gt > 0 ? row.true_positives / n_gt : 0.0;
    const std::size_t kept = row.true_positives + row.false_positives;
    row.precision =
        kept ? static_cast<double>(row.true_positives) / static_cast<double>(kept) : std::numeric_limits<double>::quiet_NaN();
    row.false_positives_per_view = row.false_positives / n_views;
    s.thresholds.push_back(row);
  }
  return s;
}

}  // namespace occamview
