#include "occamview/objects/object_memory.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

namespace occamview {

// Percentiles with linear interpolation between the order statistics at pos = q·(n − 1). This file
// is compiled without floating-point contraction (src/CMakeLists.txt): fused, pos − i would skip
// the rounding of q·(n − 1) and the value would depend on inlining. Each order statistic comes from a
// selection (nth_element) inside the range left by the previous one: O(n) per quantile, not a
// sort per quantile, and the same values as reading a sorted copy.
std::array<double, 3> percentiles3(std::vector<double>& v, const std::array<double, 3>& qs) {
  constexpr std::size_t N = 3;
  std::array<double, N> out{};
  auto lo = v.begin();
  const auto n = v.size();
  for (std::size_t k = 0; k < N; ++k) {
    const double pos = qs[k] * static_cast<double>(n - 1);
    const std::size_t i = static_cast<std::size_t>(std::floor(pos));
    const std::size_t j = std::min(i + 1, n - 1);
    const auto at_i = v.begin() + static_cast<long>(i);
    std::nth_element(lo, at_i, v.end());  // the elements before lo are the smallest already
    const double vi = *at_i;
    // v[j] of the sorted order: the smallest element after position i.
    const double vj = j == i ? vi : *std::min_element(at_i + 1, v.end());
    out[k] = vi + (pos - static_cast<double>(i)) * (vj - vi);
    lo = at_i;
  }
  return out;
}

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
      const auto [p10, p50, p90] = percentiles3(c, {0.1, 0.5, 0.9});
      e.centroid_W[a] = p50;
      e.extent_min_W[a] = p10;
      e.extent_max_W[a] = p90;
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

namespace {

// The box of eq. 6 in voxel indices: the voxels whose centre v satisfies |v_k − x_k| ≤ h_k.
struct ProxyBox {
  Vec3i lo, hi;
  bool empty() const { return lo.x() > hi.x() || lo.y() > hi.y() || lo.z() > hi.z(); }
};

ProxyBox proxyBox(const ObjectEntry& o, const OccupancyGrid& grid, const ProxyConfig& cfg) {
  const double vs = grid.voxelSize();
  const Vec3d r = o.extent();
  Vec3d hx;
  for (int a = 0; a < 3; ++a) hx[a] = std::clamp(r[a] / 2 + cfg.padding_m, cfg.h_min_m, cfg.h_max_m);
  ProxyBox b;
  for (int a = 0; a < 3; ++a) {
    b.lo[a] = std::max(0, static_cast<int>(std::ceil((o.centroid_W[a] - hx[a] - grid.origin_W()[a]) / vs - 0.5)));
    b.hi[a] = std::min(grid.dims()[a] - 1, static_cast<int>(std::floor((o.centroid_W[a] + hx[a] - grid.origin_W()[a]) / vs - 0.5)));
  }
  return b;
}

// The number of UNK voxels in the box (a scan of its labels row by row).
std::size_t countUnknown(const OccupancyGrid& grid, const ProxyBox& b) {
  if (b.empty()) return 0;
  const std::uint8_t* labels = grid.raw().data();
  const auto unk = static_cast<std::uint8_t>(VoxelState::kUnknown);
  const int nx = b.hi.x() - b.lo.x() + 1;
  std::size_t n = 0;
  for (int z = b.lo.z(); z <= b.hi.z(); ++z)
    for (int y = b.lo.y(); y <= b.hi.y(); ++y) {
      const std::uint8_t* row = labels + grid.linear({b.lo.x(), y, z});
      for (int x = 0; x < nx; ++x) n += row[x] == unk;
    }
  return n;
}

// eq. 6–8 for one object, from the labels.
ObjectProxy extractOne(const ObjectEntry& o, int j, const OccupancyGrid& grid, const ProxyBox& b, std::size_t n_unknown) {
  ObjectProxy p;
  p.object = j;
  p.weight = o.weight;
  if (b.empty()) return p;  // no voxel centre in the box
  const VoxelIndex home = grid.voxelAt(o.centroid_W);
  const std::uint8_t* labels = grid.raw().data();
  const auto unk = static_cast<std::uint8_t>(VoxelState::kUnknown);
  p.voxels.reserve(n_unknown);
  p.centers_W.reserve(n_unknown);
  p.normals_W.reserve(n_unknown);
  for (int z = b.lo.z(); z <= b.hi.z(); ++z)
    for (int y = b.lo.y(); y <= b.hi.y(); ++y) {
      const std::uint8_t* row = labels + grid.linear({b.lo.x(), y, z});
      for (int x = b.lo.x(); x <= b.hi.x(); ++x) {
        if (row[x - b.lo.x()] != unk) continue;  // eq. 7
        const VoxelIndex v{x, y, z};
        const Vec3d c = grid.center(v);
        p.voxels.push_back(v);
        p.centers_W.push_back(c);
        const Vec3d d = c - o.centroid_W;
        const bool at_centroid = v.x == home.x && v.y == home.y && v.z == home.z;
        p.normals_W.push_back(at_centroid || d.norm() == 0 ? Vec3d::Zero() : Vec3d(d.normalized()));  // eq. 8
      }
    }
  return p;
}

}  // namespace

std::vector<ObjectProxy> extractProxies(const ObjectMemory& memory, const OccupancyGrid& grid, const ProxyConfig& cfg) {
  std::vector<ObjectProxy> out;
  for (std::size_t j = 0; j < memory.objects().size(); ++j) {
    const ObjectEntry& o = memory.objects()[j];
    const ProxyBox b = proxyBox(o, grid, cfg);
    out.push_back(extractOne(o, static_cast<int>(j), grid, b, countUnknown(grid, b)));
  }
  return out;
}

const std::vector<ObjectProxy>& ProxyExtractor::extract(const ObjectMemory& memory, const OccupancyGrid& grid,
                                                        const ProxyConfig& cfg) {
  std::vector<Key> keys;
  std::vector<ObjectProxy> out;
  const std::array<double, 7> geometry{grid.origin_W().x(), grid.origin_W().y(), grid.origin_W().z(), grid.voxelSize(),
                                       static_cast<double>(grid.dims().x()), static_cast<double>(grid.dims().y()),
                                       static_cast<double>(grid.dims().z())};
  const std::uint8_t* labels = grid.raw().data();
  const auto unk = static_cast<std::uint8_t>(VoxelState::kUnknown);
  for (std::size_t j = 0; j < memory.objects().size(); ++j) {
    const ObjectEntry& o = memory.objects()[j];
    const Key key{o.centroid_W.x(), o.centroid_W.y(), o.centroid_W.z(), o.extent_min_W.x(), o.extent_min_W.y(),
                  o.extent_min_W.z(), o.extent_max_W.x(), o.extent_max_W.y(), o.extent_max_W.z(), cfg.padding_m,
                  cfg.h_min_m, cfg.h_max_m};
    const ProxyBox b = proxyBox(o, grid, cfg);
    const std::size_t n = countUnknown(grid, b);
    // The same object and grid geometry as at the last call: keep the voxels of its proxy that are
    // still UNK, in their order, with their centres and directions. A subset of the box's UNK
    // voxels of the same size is all of them, in the same order as a fresh extraction.
    ObjectProxy p;
    bool reused = false;
    if (geometry == geometry_) {
      for (std::size_t i = 0; i < keys_.size() && !reused; ++i) {
        if (keys_[i] != key) continue;
        p = std::move(last_[i]);
        keys_[i][0] = std::numeric_limits<double>::quiet_NaN();  // taken (NaN equals nothing)
        std::size_t w = 0;
        for (std::size_t k = 0; k < p.voxels.size(); ++k) {
          if (labels[grid.linear(p.voxels[k])] != unk) continue;
          p.voxels[w] = p.voxels[k];
          p.centers_W[w] = p.centers_W[k];
          p.normals_W[w] = p.normals_W[k];
          ++w;
        }
        p.voxels.resize(w);
        p.centers_W.resize(w);
        p.normals_W.resize(w);
        reused = w == n;  // else a voxel came back to UNK: extract afresh
      }
    }
    if (reused) {
      p.object = static_cast<int>(j);
      p.weight = o.weight;
    } else {
      p = extractOne(o, static_cast<int>(j), grid, b, n);
    }
    keys.push_back(key);
    out.push_back(std::move(p));
  }
  keys_ = std::move(keys);
  geometry_ = geometry;
  last_ = std::move(out);
  return last_;
}

}  // namespace occamview
