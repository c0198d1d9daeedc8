#include "occamview/objects/object_memory.h"

#include <algorithm>
#include <cmath>

namespace occamview {

namespace {

double percentile(std::vector<double> v, double q) {
  std::sort(v.begin(), v.end());
  const double pos = q * static_cast<double>(v.size() - 1);
  const std::size_t i = static_cast<std::size_t>(std::floor(pos));
  const std::size_t j = std::min(i + 1, v.size() - 1);
  return v[i] + (pos - static_cast<double>(i)) * (v[j] - v[i]);
}

}  // namespace

ObjectMemory::ObjectMemory(ObjectMemoryConfig config) : config_(config) {}

DetectionPoints ObjectMemory::clusterOf(const Detection& d, const Frame& f) const {
  DetectionPoints out;
  const int w = f.depth.width(), h = f.depth.height();
  const int x0 = std::max(0, static_cast<int>(std::floor(d.x0))), y0 = std::max(0, static_cast<int>(std::floor(d.y0)));
  const int x1 = std::min(w, static_cast<int>(std::ceil(d.x1))), y1 = std::min(h, static_cast<int>(std::ceil(d.y1)));
  struct Px {
    float depth;
    int x, y;
  };
  std::vector<Px> px;
  for (int y = y0; y < y1; ++y)
    for (int x = x0; x < x1; ++x)
      if (f.depth.at(x, y) > 0) px.push_back({f.depth.at(x, y), x, y});
  out.valid = px.size();
  if (static_cast<int>(px.size()) < config_.min_valid_pixels) return out;
  // d_c: median valid depth of the central part of the box (all of it when the centre has none).
  const double bw = d.x1 - d.x0, bh = d.y1 - d.y0, m = (1.0 - config_.center_fraction) / 2;
  std::vector<float> central;
  for (const Px& p : px) {
    if (p.x >= d.x0 + m * bw && p.x < d.x1 - m * bw && p.y >= d.y0 + m * bh && p.y < d.y1 - m * bh) central.push_back(p.depth);
  }
  if (central.empty())
    for (const Px& p : px) central.push_back(p.depth);
  std::nth_element(central.begin(), central.begin() + static_cast<long>(central.size() / 2), central.end());
  const double dc = central[central.size() / 2];
  const double half = 0.5 * std::max(bw / f.camera.fx, bh / f.camera.fy) * dc;
  const double band = std::clamp(half, config_.depth_band_min_m, config_.depth_band_max_m);
  std::vector<Px> kept;
  for (const Px& p : px)
    if (std::abs(p.depth - dc) <= band) kept.push_back(p);
  px.swap(kept);
  const std::size_t chosen_begin = 0, chosen_end = px.size();
  for (std::size_t i = chosen_begin; i < chosen_end; ++i) {
    const Vec3f p_C = f.camera.unproject(Vec2f(static_cast<float>(px[i].x), static_cast<float>(px[i].y)), px[i].depth);
    out.cluster_W.push_back((f.T_W_C * p_C).cast<double>());
  }
  return out;
}

int ObjectMemory::update(const std::vector<Detection>& detections, const Frame& frame) {
  int used = 0;
  for (const Detection& d : detections) {
    const DetectionPoints pts = clusterOf(d, frame);
    if (pts.cluster_W.empty()) continue;
    ObjectEntry e;
    e.label = d.label;
    e.weight = d.score;
    e.points = pts.cluster_W.size();
    e.observations = 1;
    if (d.instance >= 0) e.instances.push_back(d.instance);
    for (int a = 0; a < 3; ++a) {
      std::vector<double> c;
      c.reserve(pts.cluster_W.size());
      for (const auto& p : pts.cluster_W) c.push_back(p[a]);
      e.centroid_W[a] = percentile(c, 0.5);
      e.extent_min_W[a] = percentile(c, 0.1);
      e.extent_max_W[a] = percentile(c, 0.9);
    }
    ++used;
    // Merge into the nearest object of the same label within δ_merge.
    ObjectEntry* best = nullptr;
    double best_d = config_.merge_distance_m;
    for (auto& o : objects_) {
      if (o.label != e.label) continue;
      const double dist = (o.centroid_W - e.centroid_W).norm();
      if (dist < best_d) {
        best_d = dist;
        best = &o;
      }
    }
    if (!best) {
      objects_.push_back(e);
      continue;
    }
    const double wa = static_cast<double>(best->points), wb = static_cast<double>(e.points);
    best->centroid_W = (wa * best->centroid_W + wb * e.centroid_W) / (wa + wb);
    best->extent_min_W = best->extent_min_W.cwiseMin(e.extent_min_W);
    best->extent_max_W = best->extent_max_W.cwiseMax(e.extent_max_W);
    best->weight = std::max(best->weight, e.weight);
    best->points += e.points;
    best->observations += 1;
    for (auto id : e.instances)
      if (std::find(best->instances.begin(), best->instances.end(), id) == best->instances.end()) best->instances.push_back(id);
    std::sort(best->instances.begin(), best->instances.end());
  }
  return used;
}

std::vector<ObjectProxy> extractProxies(const ObjectMemory& memory, const OccupancyGrid& grid, const ProxyConfig& cfg) {
  std::vector<ObjectProxy> out;
  const double vs = grid.voxelSize();
  for (std::size_t j = 0; j < memory.objects().size(); ++j) {
    const ObjectEntry& o = memory.objects()[j];
    ObjectProxy p;
    p.object = static_cast<int>(j);
    p.weight = o.weight;
    const Vec3d r = o.extent();
    Vec3d hx;
    for (int a = 0; a < 3; ++a) hx[a] = std::clamp(r[a] / 2 + cfg.padding_m, cfg.h_min_m, cfg.h_max_m);
    // Voxels whose centre v satisfies |v_k − x_k| ≤ h_k (eq. 6).
    Vec3i lo, hi;
    for (int a = 0; a < 3; ++a) {
      lo[a] = std::max(0, static_cast<int>(std::ceil((o.centroid_W[a] - hx[a] - grid.origin_W()[a]) / vs - 0.5)));
      hi[a] = std::min(grid.dims()[a] - 1, static_cast<int>(std::floor((o.centroid_W[a] + hx[a] - grid.origin_W()[a]) / vs - 0.5)));
    }
    const VoxelIndex home = grid.voxelAt(o.centroid_W);
    for (int z = lo.z(); z <= hi.z(); ++z)
      for (int y = lo.y(); y <= hi.y(); ++y)
        for (int x = lo.x(); x <= hi.x(); ++x) {
          const VoxelIndex v{x, y, z};
          if (grid.tri(v) != TriState::kUnk) continue;  // eq. 7
          const Vec3d c = grid.center(v);
          p.voxels.push_back(v);
          p.centers_W.push_back(c);
          const Vec3d d = c - o.centroid_W;
          const bool at_centroid = v.x == home.x && v.y == home.y && v.z == home.z;
          p.normals_W.push_back(at_centroid || d.norm() == 0 ? Vec3d::Zero() : Vec3d(d.normalized()));  // eq. 8
        }
    out.push_back(std::move(p));
  }
  return out;
}

}  // namespace occamview
