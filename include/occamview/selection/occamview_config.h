#pragma once
// The occamview.* settings: λ and τ of the floor rule, τ_conf of the object memory, the frustum and
// the indicators of eq. 9, pruning, and the proxy shell (eq. 6–8).

#include "occamview/objects/object_memory.h"
#include "occamview/selection/floor_rule.h"

namespace occamview {

struct OccamViewConfig {
  double lambda = 0.5;  ///< λ of eq. 10
  double tau = 0.85;    ///< τ of eq. 12
  /// τ_conf: objects with w_j below this are not used (eq. 9's A_t). 0.5, above η_det = 0.25: an
  /// object counts once one detection of it was confident (the oracle: ≈ 700 visible pixels,
  /// 1.4 % of a 300×170 view; YOLOX: a clear box).
  double tau_conf = 0.5;
  ScoreNormalisation normalisation = ScoreNormalisation::kMax;
  double near_m = 0.2;  ///< frustum depth range of eq. 9 (the sensor's)
  double far_m = 10.0;
  bool occlusion = true;  ///< false: vis ≡ 1 (ablation no-occlusion)
  bool outward = true;    ///< false: outward test ≡ 1 (ablation no-outward)
  /// true: compute the exact AC only where the choice needs it (the positions of C_floor, then
  /// positions in decreasing order of an upper bound until the largest exact AC reaches the next
  /// bound, or until the floor's winner is the same for every maximum the bounds still allow; see
  /// OccamViewSelector::select). Same choice, reason, floor and ACs as false, which computes AC at
  /// every candidate; the winner's ac_hat and s are NaN when the exact maximum was not needed. Only
  /// with division by the maximum (min–max needs every AC).
  bool prune = true;
  ProxyConfig proxy;
  void validate() const;
};

}  // namespace occamview
