#include "occamview/nbv/info_gain.h"

#include <algorithm>
#include <cmath>

#include "occamview/core/error.h"

namespace occamview {

PinholeCamera downscaledCamera(const PinholeCamera& c, int factor) {
  if (factor < 1) throw ConfigError("info_gain.downscale: " + std::to_string(factor) + " is not >= 1");
  PinholeCamera d;
  d.width = (c.width + factor - 1) / factor;
  d.height = (c.height + factor - 1) / factor;
  const float sx = static_cast<float>(d.width) / c.width, sy = static_cast<float>(d.height) / c.height;
  d.fx = c.fx * sx;
  d.fy = c.fy * sy;
  // Pixel centres at integers: the image edge −0.5 maps to −0.5, so c' = (c + 0.5)·s − 0.5.
  d.cx = (c.cx + 0.5f) * sx - 0.5f;
  d.cy = (c.cy + 0.5f) * sy - 0.5f;
  return d;
}

InfoGain::InfoGain(const PinholeCamera& sensor, InfoGainConfig config)
    : camera_(downscaledCamera(sensor, config.downscale)), config_(config) {}

std::vector<int> InfoGain::uncoveredPixels(const GaussianMap& map, const std::vector<Pose>& poses) const {
  std::vector<int> out(poses.size(), pixels());
  if (poses.empty() || map.size() == 0) return out;
  // Groups of consecutive poses at one position.
  std::vector<std::size_t> starts;
  for (std::size_t i = 0; i < poses.size(); ++i) {
    if (i == 0 || !(poses[i].translation() == poses[i - 1].translation())) starts.push_back(i);
  }
  starts.push_back(poses.size());
  RasterConfig rc = config_.raster;
  rc.num_threads = 1;  // the parallelism is over candidate positions
  const Rasterizer<float> raster(rc);
  const GaussianParams<float> g = gaussianParams(map);
  const CoverageCache<float> cache = raster.prepareCoverage(g);
  const long groups = static_cast<long>(starts.size()) - 1;
  const int threads = config_.num_threads > 0 ? config_.num_threads : 0;
#pragma omp parallel for schedule(dynamic, 1) num_threads(threads) if (threads != 1)
  for (long k = 0; k < groups; ++k) {
    const std::size_t a = starts[static_cast<std::size_t>(k)], b = starts[static_cast<std::size_t>(k) + 1];
    const std::vector<Pose> views(poses.begin() + static_cast<long>(a), poses.begin() + static_cast<long>(b));
    const auto cov = raster.coverageViews(g, camera_, views, &cache);
    for (std::size_t i = 0; i < cov.size(); ++i) {
      out[a + i] = static_cast<int>(std::count(cov[i].begin(), cov[i].end(), std::uint8_t{0}));
    }
  }
  return out;
}

std::vector<double> geometricGain(const std::vector<double>& ig, const std::vector<Vec3d>& positions_W, const Vec3d& current_W) {
  if (ig.size() != positions_W.size()) throw ConfigError("geometricGain: ig and positions differ in length");
  std::vector<double> out(ig.size(), 0.0);
  double sum_ig = 0;
  for (double v : ig) sum_ig += v;
  if (ig.empty() || !(sum_ig > 0)) return out;
  std::vector<double> d(ig.size());
  double dmax = -1;
  for (std::size_t i = 0; i < ig.size(); ++i) {
    d[i] = (positions_W[i] - current_W).norm() + 1e-6;
    dmax = std::max(dmax, d[i]);
  }
  double z = 0;
  for (double v : d) z += std::exp(v - dmax);
  for (std::size_t i = 0; i < ig.size(); ++i) {
    const double softmax = std::exp(d[i] - dmax) / z;
    out[i] = (1.0 - softmax) * ig[i] / sum_ig;
  }
  return out;
}

}  // namespace occamview
