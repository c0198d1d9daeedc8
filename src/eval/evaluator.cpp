#include "occamview/eval/evaluator.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <deque>
#include <limits>
#include <nlohmann/json.hpp>
#include <numbers>
#include <optional>
#include <ostream>
#include <random>

#include "nearest_grid.h"
#include "occamview/core/error.h"
#include "occamview/core/file_io.h"
#include "occamview/core/ply_io.h"
#include "occamview/core/rng.h"
#include "occamview/core/threads.h"
#include "occamview/eval/eval_cache.h"
#include "occamview/eval/metrics_json.h"
#include "occamview/sim/raycaster.h"
#include "occamview/sim/simulator.h"
#include "occamview/splat/loss.h"
#include "occamview/splat/rasterizer.h"

namespace occamview {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

double uniform01(std::mt19937_64& rng) { return static_cast<double>(rng() >> 11) * 0x1.0p-53; }

std::vector<float> nnDistances(const std::vector<Vec3f>& query, const std::vector<Vec3f>& target, int threads) {
  if (target.empty() || query.empty()) return std::vector<float>(query.size(), std::numeric_limits<float>::quiet_NaN());
  return NearestGrid(target).distances(query, threads);
}

double meanOf(const std::vector<float>& v, const std::vector<std::uint8_t>* mask = nullptr) {
  double s = 0;
  std::size_t n = 0;
  for (std::size_t i = 0; i < v.size(); ++i) {
    if (mask && !(*mask)[i]) continue;
    s += v[i];
    ++n;
  }
  return n ? s / static_cast<double>(n) : kNaN;
}

PointMetrics subsetMetrics(const std::vector<float>& gt_to_recon, const std::vector<std::uint8_t>* mask, double threshold_m,
                           double accuracy_cm) {
  PointMetrics m;
  std::size_t covered = 0;
  for (std::size_t i = 0; i < gt_to_recon.size(); ++i) {
    if (mask && !(*mask)[i]) continue;
    ++m.gt_points;
    if (gt_to_recon[i] < threshold_m) ++covered;  // NaN (no reconstruction) is never covered
  }
  m.completion_cm = 100.0 * meanOf(gt_to_recon, mask);
  m.completion_ratio_pct = m.gt_points ? 100.0 * static_cast<double>(covered) / static_cast<double>(m.gt_points) : kNaN;
  m.accuracy_cm = accuracy_cm;
  return m;
}

}  // namespace

void EvalConfig::validate() const {
  auto positive = [](double v, const char* name) {
    if (!(v > 0)) throw ConfigError(std::string("eval.") + name + ": " + std::to_string(v) + " is not > 0");
  };
  if (gt_points < 1) throw ConfigError("eval.gt_points: " + std::to_string(gt_points) + " is not >= 1");
  if (!(gt_density_per_m2 >= 0 && gt_density_per_m2 <= 1e6)) {
    throw ConfigError("eval.gt_density_per_m2: " + std::to_string(gt_density_per_m2) + " is not in [0, 1e6]");
  }
  if (accuracy != "surface" && accuracy != "samples") {
    throw ConfigError("eval.accuracy: '" + accuracy + "' is not surface or samples");
  }
  positive(completion_threshold_m, "completion_threshold_m");
  positive(thin_voxel_m, "thin_voxel_m");
  positive(observable_voxel_m, "observable_voxel_m");
  positive(observable_range_m, "observable_range_m");
  positive(viewpoint_spacing_m, "viewpoint_spacing_m");
  if (viewpoint_tests < 0) throw ConfigError("eval.viewpoint_tests: " + std::to_string(viewpoint_tests) + " is < 0");
  if (render_views < 0) throw ConfigError("eval.render_views: " + std::to_string(render_views) + " is < 0");
}

SurfaceSamples sampleSurface(const Mesh& mesh, int n, std::uint64_t seed) {
  SurfaceSamples s;
  const std::size_t nt = mesh.numTriangles();
  std::vector<double> cum(nt);
  double total = 0;
  for (std::size_t t = 0; t < nt; ++t) {
    const auto& tri = mesh.triangles[t];
    const Vec3d a = mesh.positions_W[tri[0]].cast<double>(), b = mesh.positions_W[tri[1]].cast<double>(),
                c = mesh.positions_W[tri[2]].cast<double>();
    total += 0.5 * (b - a).cross(c - a).norm();
    cum[t] = total;
  }
  if (!(total > 0)) throw ConfigError("sampleSurface: the mesh has no area");
  std::mt19937_64 rng = rngStream(seed, RngStream::kEvalGtPoints);
  s.points.reserve(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) {
    const double r = uniform01(rng) * total;
    const std::size_t t =
        std::min<std::size_t>(static_cast<std::size_t>(std::upper_bound(cum.begin(), cum.end(), r) - cum.begin()), nt - 1);
    const double sq = std::sqrt(uniform01(rng)), u2 = uniform01(rng);
    const double wa = 1.0 - sq, wb = sq * (1.0 - u2), wc = sq * u2;
    const auto& tri = mesh.triangles[t];
    const Vec3d a = mesh.positions_W[tri[0]].cast<double>(), b = mesh.positions_W[tri[1]].cast<double>(),
                c = mesh.positions_W[tri[2]].cast<double>();
    s.points.push_back((wa * a + wb * b + wc * c).cast<float>());
    s.normals.push_back((b - a).cross(c - a).normalized().cast<float>());
    s.instance.push_back(mesh.face_instance[t]);
  }
  return s;
}

bool ReachableSpace::at(const Vec3d& p) const {
  const Vec3d q = (p - origin_W) / voxel_m;
  const int x = static_cast<int>(std::floor(q.x())), y = static_cast<int>(std::floor(q.y())),
            z = static_cast<int>(std::floor(q.z()));
  if (x < 0 || y < 0 || z < 0 || x >= dims.x() || y >= dims.y() || z >= dims.z()) return false;
  return reachable[(static_cast<std::size_t>(z) * dims.y() + y) * dims.x() + x] != 0;
}

ReachableSpace reachableSpace(const Raycaster& rays, const Aabb& bounds_W, const Vec3d& start_W, double voxel_m,
                              int num_threads) {
  ReachableSpace s;
  s.voxel_m = voxel_m;
  s.origin_W = bounds_W.min.cast<double>();
  const Vec3d ext = (bounds_W.max - bounds_W.min).cast<double>();
  for (int a = 0; a < 3; ++a) s.dims[a] = std::max(1, static_cast<int>(std::ceil(ext[a] / voxel_m - 1e-9)));
  const std::size_t nx = static_cast<std::size_t>(s.dims.x()), ny = static_cast<std::size_t>(s.dims.y()),
                    nz = static_cast<std::size_t>(s.dims.z());
  const std::size_t n = nx * ny * nz;
  // open[i] bit a: the face towards +axis a is passable (the segment between centres hits nothing).
  std::vector<std::uint8_t> open(n, 0);
  const long ln = static_cast<long>(n);
#pragma omp parallel for schedule(static) num_threads(resolveThreads(num_threads))
  for (long li = 0; li < ln; ++li) {
    const std::size_t i = static_cast<std::size_t>(li);
    const int x = static_cast<int>(i % nx), y = static_cast<int>((i / nx) % ny), z = static_cast<int>(i / (nx * ny));
    const Vec3f c = s.center(x, y, z).cast<float>();
    const int coord[3] = {x, y, z};
    std::uint8_t bits = 0;
    for (int a = 0; a < 3; ++a) {
      if (coord[a] + 1 >= s.dims[a]) continue;
      Vec3f d = Vec3f::Zero();
      d[a] = static_cast<float>(voxel_m);
      if (!rays.occluded(c, d, 0.f, 1.f)) bits |= static_cast<std::uint8_t>(1u << a);
    }
    open[i] = bits;
  }
  const Vec3d q = (start_W - s.origin_W) / voxel_m;
  const Vec3i sv(static_cast<int>(std::floor(q.x())), static_cast<int>(std::floor(q.y())), static_cast<int>(std::floor(q.z())));
  if ((sv.array() < 0).any() || (sv.array() >= s.dims.array()).any()) {
    throw ConfigError("evaluation: the start position lies outside the scene bounds");
  }
  s.reachable.assign(n, 0);
  std::deque<std::size_t> queue;
  const std::size_t start = (static_cast<std::size_t>(sv.z()) * ny + sv.y()) * nx + sv.x();
  s.reachable[start] = 1;
  queue.push_back(start);
  const std::size_t stride[3] = {1, nx, nx * ny};
  while (!queue.empty()) {
    const std::size_t i = queue.front();
    queue.pop_front();
    ++s.count;
    const int coord[3] = {static_cast<int>(i % nx), static_cast<int>((i / nx) % ny), static_cast<int>(i / (nx * ny))};
    for (int a = 0; a < 3; ++a) {
      if ((open[i] >> a) & 1u) {  // +a
        const std::size_t j = i + stride[a];
        if (!s.reachable[j]) {
          s.reachable[j] = 1;
          queue.push_back(j);
        }
      }
      if (coord[a] > 0) {  // −a: the neighbour's +a face
        const std::size_t j = i - stride[a];
        if (((open[j] >> a) & 1u) && !s.reachable[j]) {
          s.reachable[j] = 1;
          queue.push_back(j);
        }
      }
    }
  }
  return s;
}

std::vector<std::uint8_t> observableMask(const Raycaster& rays, const ReachableSpace& space, const SurfaceSamples& gt,
                                         const EvalConfig& config) {
  std::vector<Vec3f> viewpoints;
  const int k = std::max(1, static_cast<int>(std::lround(config.viewpoint_spacing_m / space.voxel_m)));
  for (int pass = 0; pass < 2 && viewpoints.empty(); ++pass) {
    const int step = pass == 0 ? k : 1;  // a space smaller than the lattice uses every voxel
    for (int z = 0; z < space.dims.z(); ++z)
      for (int y = 0; y < space.dims.y(); ++y)
        for (int x = 0; x < space.dims.x(); ++x) {
          if (x % step || y % step || z % step) continue;
          if (space.reachable[(static_cast<std::size_t>(z) * space.dims.y() + y) * space.dims.x() + x]) {
            viewpoints.push_back(space.center(x, y, z).cast<float>());
          }
        }
  }
  std::vector<std::uint8_t> obs(gt.points.size(), 0);
  if (viewpoints.empty()) return obs;
  const PointTree index(viewpoints);
  const std::size_t kn = std::min<std::size_t>(static_cast<std::size_t>(config.viewpoint_tests), viewpoints.size());
  const float range = static_cast<float>(config.observable_range_m);
  auto sees = [&](const Vec3f& from, const Vec3f& p) {
    const Vec3f d = p - from;
    const float len = d.norm();
    if (len > range) return false;
    if (len < 1e-4f) return true;
    return !rays.occluded(from, d, 0.f, 1.f - 0.002f / len);  // stop 2 mm short of the surface itself
  };
  const long n = static_cast<long>(gt.points.size());
  const int threads = resolveThreads(config.num_threads);
#pragma omp parallel num_threads(threads)
  {
    std::vector<std::uint32_t> idx(kn);
    std::vector<float> d2(kn);
#pragma omp for schedule(dynamic, 256)
    for (long li = 0; li < n; ++li) {
      const std::size_t i = static_cast<std::size_t>(li);
      const Vec3f p = gt.points[i], nrm = gt.normals[i];
      bool seen = false;
      for (int side = -1; side <= 1 && !seen; side += 2) {
        for (double off : {0.05, 0.15, 0.25}) {
          const Vec3d q = (p + static_cast<float>(side * off) * nrm).cast<double>();
          if (!space.at(q)) continue;
          const Vec3d qq = (q - space.origin_W) / space.voxel_m;
          const Vec3f c = space
                              .center(static_cast<int>(std::floor(qq.x())), static_cast<int>(std::floor(qq.y())),
                                      static_cast<int>(std::floor(qq.z())))
                              .cast<float>();
          if (sees(c, p)) {
            seen = true;
            break;
          }
        }
      }
      if (!seen && kn > 0) {
        const std::size_t found = index.knn(p, kn, idx.data(), d2.data());
        for (std::size_t j = 0; j < found && !seen; ++j) {
          if (std::sqrt(d2[j]) > range) break;
          seen = sees(viewpoints[idx[j]], p);
        }
      }
      obs[i] = seen ? 1 : 0;
    }
  }
  return obs;
}

PointMetrics pointMetrics(const std::vector<Vec3f>& recon, const std::vector<Vec3f>& gt, double threshold_m,
                          std::vector<float>* gt_to_recon_m) {
  std::vector<float> g2r = nnDistances(gt, recon, 0);
  const std::vector<float> r2g = nnDistances(recon, gt, 0);
  PointMetrics m = subsetMetrics(g2r, nullptr, threshold_m, 100.0 * meanOf(r2g));
  if (gt_to_recon_m) *gt_to_recon_m = std::move(g2r);
  return m;
}

int gtSampleCount(const Mesh& mesh, const EvalConfig& config) {
  if (!(config.gt_density_per_m2 > 0)) return config.gt_points;
  const double n = std::ceil(config.gt_density_per_m2 * mesh.area());
  if (!(n <= 5e7)) {
    throw ConfigError("eval.gt_density_per_m2: " + std::to_string(config.gt_density_per_m2) + " per m² of a " +
                      std::to_string(mesh.area()) + " m² mesh is over 50 million GT points");
  }
  return std::max(1000, static_cast<int>(n));
}

Evaluator::Evaluator(const Scene& scene, const Simulator& sim, EvalConfig config, const EvalCache* cache)
    : scene_(scene), rays_(sim.raycaster()), config_(config) {
  config_.validate();
  if (&sim.scene() != &scene) throw ConfigError("Evaluator: the simulator renders another scene");
  // The preparation from the cache when it holds this scene's (verified, bit-identical to a
  // recomputation), else computed and stored for the next episode of the scene.
  std::optional<EvalPreparation> prep;
  std::string descriptor;
  if (cache) {
    descriptor = evalPreparationDescriptor(scene, config_);
    prep = cache->load(descriptor, &cache_outcome_);
  }
  if (!prep) {
    prep = prepareEvaluation(scene, sim.raycaster(), config_);
    if (cache) {
      std::string why;
      if (!cache->store(descriptor, *prep, &why)) cache_error_ = why;
    }
  }
  gt_ = std::move(prep->gt);
  space_ = std::move(prep->space);
  observable_ = std::move(prep->observable);
  is_object_.resize(gt_.points.size());
  for (std::size_t i = 0; i < gt_.points.size(); ++i) {
    const auto id = static_cast<std::size_t>(gt_.instance[i]);
    is_object_[i] = id < scene.objects.size() && !scene.objects[id].structural;
  }
  for (std::size_t i = 0; i < gt_.points.size(); ++i)
    if (observable_[i]) obs_points_.push_back(gt_.points[i]);
  for (const Pose& T : prep->view_poses) views_.push_back(sim.render(T));
}

std::vector<Pose> randomViewPoses(const ReachableSpace& space, int n, std::mt19937_64& rng) {
  std::vector<Vec3f> sites;
  const Vec3i d = space.dims;
  auto reach = [&](int x, int y, int z) {
    return x >= 0 && y >= 0 && z >= 0 && x < d.x() && y < d.y() && z < d.z() &&
           space.reachable[(static_cast<std::size_t>(z) * d.y() + y) * d.x() + x];
  };
  for (int z = 0; z < d.z(); ++z)
    for (int y = 0; y < d.y(); ++y)
      for (int x = 0; x < d.x(); ++x) {
        bool ok = true;
        for (int dz = -1; dz <= 1 && ok; ++dz)
          for (int dy = -1; dy <= 1 && ok; ++dy)
            for (int dx = -1; dx <= 1 && ok; ++dx) ok = reach(x + dx, y + dy, z + dz);
        if (ok) sites.push_back(space.center(x, y, z).cast<float>());
      }
  std::vector<Pose> out;
  if (sites.empty()) return out;
  for (int v = 0; v < n; ++v) {
    const Vec3f c = sites[static_cast<std::size_t>(rng() % sites.size())];
    const double yaw = 2 * std::numbers::pi * uniform01(rng);
    const double fz = -0.4 + 0.6 * uniform01(rng);
    const Vec3f fwd(static_cast<float>(std::cos(yaw)), static_cast<float>(std::sin(yaw)), static_cast<float>(fz));
    out.push_back(lookAt(c, fwd.normalized()));
  }
  return out;
}

Evaluator::~Evaluator() = default;

EvalMetrics Evaluator::evaluatePoints(const std::vector<Vec3f>& recon, CoverageLabels* labels) const {
  EvalMetrics m;
  m.recon_points = recon.size();
  const std::vector<float> g2r = nnDistances(gt_.points, recon, config_.num_threads);
  // The GT's and the observable GT's grids are built once, at the first evaluation.
  std::call_once(grids_once_, [this] {
    gt_grid_ = std::make_shared<const NearestGrid>(gt_.points);
    obs_grid_ = std::make_shared<const NearestGrid>(obs_points_);
  });
  std::vector<std::uint32_t> nearest_gt;
  const std::vector<float> r2g = gt_grid_->distances(recon, config_.num_threads, &nearest_gt);
  // To the observable GT: the same distance wherever the nearest GT sample is observable (it is
  // then the nearest observable one too); the others are searched among the observable samples.
  std::vector<float> r2obs(recon.size(), std::numeric_limits<float>::quiet_NaN());
  if (!obs_points_.empty()) {
    std::vector<Vec3f> rest;
    std::vector<std::size_t> rest_at;
    for (std::size_t i = 0; i < recon.size(); ++i) {
      if (observable_[nearest_gt[i]]) {
        r2obs[i] = r2g[i];
      } else {
        rest.push_back(recon[i]);
        rest_at.push_back(i);
      }
    }
    const std::vector<float> d = obs_grid_->distances(rest, config_.num_threads);
    for (std::size_t k = 0; k < rest.size(); ++k) r2obs[rest_at[k]] = d[k];
  }
  const double thr = config_.completion_threshold_m;
  const double acc_samples = 100.0 * meanOf(r2g), acc_obs_samples = 100.0 * meanOf(r2obs);
  // Accuracy to the surface: every reconstruction point's exact distance to the GT mesh (one
  // value for both subsets: a map point is accurate when it lies on the scene, observable or not).
  double acc_surface = acc_samples;
  if (config_.accuracy == "surface") {
    std::vector<float> r2s(recon.size());
    const int threads = resolveThreads(config_.num_threads);
#pragma omp parallel for schedule(static) num_threads(threads)
    for (std::size_t i = 0; i < recon.size(); ++i) {
      // The nearest GT sample lies on the mesh (within float rounding, far below the 0.1 mm
      // margin), so the mesh is no farther than it: the search starts with that radius and
      // visits only what may be nearer. The answer is the nearest triangle's distance either way.
      const float bound = std::isfinite(r2g[i]) ? r2g[i] * (1 + 1e-5f) + 1e-4f : std::numeric_limits<float>::infinity();
      r2s[i] = rays_.surfaceDistance(recon[i], bound);
      if (std::isinf(r2s[i]) && std::isfinite(bound)) r2s[i] = rays_.surfaceDistance(recon[i]);
    }
    acc_surface = 100.0 * meanOf(r2s);
  }
  const bool surface = config_.accuracy == "surface";
  m.all = subsetMetrics(g2r, nullptr, thr, surface ? acc_surface : acc_samples);
  m.all.accuracy_samples_cm = acc_samples;
  m.observable = subsetMetrics(g2r, &observable_, thr, surface ? acc_surface : acc_obs_samples);
  m.observable.accuracy_samples_cm = acc_obs_samples;
  m.objects_all = subsetMetrics(g2r, &is_object_, thr, kNaN);
  std::vector<std::uint8_t> obs_obj(g2r.size());
  for (std::size_t i = 0; i < obs_obj.size(); ++i) obs_obj[i] = observable_[i] && is_object_[i];
  m.objects_observable = subsetMetrics(g2r, &obs_obj, thr, kNaN);
  // Per class a mask; per instance its points' distances in GT order (the same sums as a mask).
  std::map<std::string, std::vector<std::uint8_t>> by_class;
  std::map<std::int32_t, std::vector<float>> by_instance;
  for (std::size_t i = 0; i < obs_obj.size(); ++i) {
    if (!obs_obj[i]) continue;
    auto& mask = by_class[scene_.objects[static_cast<std::size_t>(gt_.instance[i])].class_name];
    if (mask.empty()) mask.assign(obs_obj.size(), 0);
    mask[i] = 1;
    by_instance[gt_.instance[i]].push_back(g2r[i]);
  }
  for (const auto& [cls, mask] : by_class) m.objects_by_class[cls] = subsetMetrics(g2r, &mask, thr, kNaN);
  for (const auto& [id, d] : by_instance) {
    m.objects_by_instance[id] = {scene_.objects[static_cast<std::size_t>(id)].class_name, subsetMetrics(d, nullptr, thr, kNaN)};
  }
  if (labels) {
    labels->distance_m = g2r;
    labels->covered.resize(g2r.size());
    for (std::size_t i = 0; i < g2r.size(); ++i) labels->covered[i] = g2r[i] < thr;
  }
  return m;
}

EvalMetrics Evaluator::evaluate(const GaussianMap& map, CoverageLabels* labels) const {
  for (std::size_t i = 0; i < map.size(); ++i) {
    for (int a = 0; a < 3; ++a) {
      const float c = map.means[3 * i + static_cast<std::size_t>(a)];
      if (!(std::abs(c) <= kMaxMeanM)) {
        throw FormatError("evaluate: Gaussian " + std::to_string(i) + " has a mean coordinate " + std::to_string(c) +
                          " (beyond " + std::to_string(kMaxMeanM) + " m: the map is broken)");
      }
    }
  }
  EvalMetrics m = evaluatePoints(thinnedCenters(map, config_.thin_voxel_m), labels);
  m.gaussians = map.size();
  m.render_views = static_cast<int>(views_.size());
  if (views_.empty() || map.size() == 0) return m;  // no rendering metrics (NaN)
  RasterConfig rc;
  rc.num_threads = config_.num_threads;
  const Rasterizer<float> raster(rc);
  const GaussianParams<float> g = gaussianParams(map);
  double psnr = 0, ssim_sum = 0, dl1 = 0;
  RenderOutput<float> r;  // one set of buffers for every view
  std::vector<float> gt, pred;
  for (const Frame& f : views_) {
    raster.forward(g, f.camera, f.T_W_C, r);
    gt.resize(f.rgb.size());
    pred.resize(r.color.size());
    double se = 0;
    for (std::size_t i = 0; i < gt.size(); ++i) {
      gt[i] = f.rgb.data()[i] / 255.f;
      pred[i] = std::clamp(r.color[i], 0.f, 1.f);
      se += static_cast<double>(pred[i] - gt[i]) * (pred[i] - gt[i]);
    }
    const double mse = std::max(se / static_cast<double>(gt.size()), 1e-12);
    psnr += -10.0 * std::log10(mse);
    ssim_sum += ssim<float>(pred, gt, f.camera.width, f.camera.height, nullptr, config_.num_threads);
    double s = 0;
    std::size_t nv = 0;
    const auto& depth = f.depth.values();
    for (std::size_t i = 0; i < depth.size(); ++i) {
      if (depth[i] > 0) {
        s += std::abs(depth[i] - r.depth[i]);
        ++nv;
      }
    }
    dl1 += nv ? 100.0 * s / static_cast<double>(nv) : 0.0;
  }
  const double nvw = static_cast<double>(views_.size());
  m.psnr_db = psnr / nvw;
  m.ssim = ssim_sum / nvw;
  m.depth_l1_cm = dl1 / nvw;
  m.render_views = static_cast<int>(views_.size());
  return m;
}

void writeCoverageLabels(const std::string& path, const Evaluator& ev, const CoverageLabels& labels) {
  const auto& gt = ev.gt();
  if (labels.covered.size() != gt.points.size()) throw ConfigError("writeCoverageLabels: labels are for another GT");
  const auto& obs = ev.observable();
  std::vector<PlyColumn> columns;
  for (int k = 0; k < 3; ++k) {
    columns.push_back(
        plyColumn<float>(std::string(1, static_cast<char>('x' + k)), [&gt, k](std::size_t i) { return gt.points[i][k]; }));
  }
  columns.push_back(plyColumn<std::int32_t>("instance", [&gt](std::size_t i) { return gt.instance[i]; }));
  columns.push_back(
      plyColumn<std::uint8_t>("observable", [&obs](std::size_t i) { return static_cast<std::uint8_t>(obs[i] ? 1 : 0); }));
  columns.push_back(plyColumn<std::uint8_t>(
      "covered", [&labels](std::size_t i) { return static_cast<std::uint8_t>(labels.covered[i] ? 1 : 0); }));
  columns.push_back(plyColumn<float>("distance_m", [&labels](std::size_t i) {  // -1 where there is none
    return std::isfinite(labels.distance_m[i]) ? labels.distance_m[i] : -1.f;
  }));
  writePlyColumns(path, "vertex", gt.points.size(), columns,
                  {"OccamView coverage labels: covered = GT point within the completion threshold"});
}

std::string evaluationJson(const std::string& scene_name, const std::string& map_name, const EvalMetrics& m) {
  nlohmann::json j = evalMetricsJson(m);
  j["scene"] = scene_name;
  j["map"] = map_name;
  return j.dump(2) + "\n";
}

}  // namespace occamview
