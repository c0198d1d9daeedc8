#pragma once
// Rendering-based geometric information gain (docs/backbone.md §5): the Gaussian map is rendered
// (coverage only) at every candidate at a reduced resolution; IG = pixels with no coverage;
// IG_geo = (1 − softmax(d)) · IG / Σ IG with d the distance to the current position. The
// simulator is never rendered at a candidate.

#include <vector>

#include "occamview/core/camera.h"
#include "occamview/splat/gaussian_map.h"
#include "occamview/splat/rasterizer.h"

namespace occamview {

struct InfoGainConfig {
  /// The IG render is the sensor camera scaled down by this in each axis (docs/backbone.md §5
  /// deviation: a quarter, 43×75 for the 170×300 sensor).
  int downscale = 4;
  RasterConfig raster;
  int num_threads = 0;  ///< OpenMP threads over candidate positions; 0 = default
};

/// The sensor camera with width, height and focal lengths divided by `factor` (rounded up), the
/// principal point moved so the image keeps the same field of view.
PinholeCamera downscaledCamera(const PinholeCamera& camera, int factor);

class InfoGain {
 public:
  InfoGain(const PinholeCamera& sensor, InfoGainConfig config = {});
  const PinholeCamera& camera() const { return camera_; }
  int pixels() const { return camera_.width * camera_.height; }
  /// Uncovered pixels of the coverage render at each pose. Consecutive poses with the same
  /// position share one projection. Deterministic at any thread count.
  std::vector<int> uncoveredPixels(const GaussianMap& map, const std::vector<Pose>& poses) const;

 private:
  PinholeCamera camera_;
  InfoGainConfig config_;
};

/// IG_geo of docs/backbone.md §5 over a pool: distances d = |t − t_current| + 1e-6 m, softmax over the
/// pool. All zeros when Σ IG = 0.
std::vector<double> geometricGain(const std::vector<double>& ig, const std::vector<Vec3d>& positions_W, const Vec3d& current_W);

}  // namespace occamview
