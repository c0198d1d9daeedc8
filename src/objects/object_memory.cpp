#include "occamview/objects/object_memory.h"

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <limits>

namespace occamview {

// Percentiles with linear interpolation between the order statistics at pos = q·(n − 1). This file
// is compiled without floating-point contraction (src/CMakeLists.txt): fused, pos − i would skip
// the rounding of q·(n − 1) and the value would depend on inlining. The order statistics are
// exact (the values a sorted copy holds at those ranks), from one histogram pass and selections
// inside the few buckets that hold them; see orderStatistics.
namespace {

template <typename T>
T minOf(T a, T b) {
  return b < a ? b : a;
}
template <typename T>
T maxOf(T a, T b) {
  return a < b ? b : a;
}

// The elements of sorted ranks ranks[0] ≤ … ≤ ranks[m − 1] of v[0, n), by selections one after
// the other: after the one at r, every element past r is ≥ v[r], so the next rank's element is
// found in what lies past r.
template <typename T>
void selectRanks(T* v, std::size_t n, const std::size_t* ranks, std::size_t m, T* out) {
  std::size_t from = 0;
  for (std::size_t k = 0; k < m; ++k) {
    if (k > 0 && ranks[k] == ranks[k - 1]) {
      out[k] = out[k - 1];
      continue;
    }
    std::nth_element(v + from, v + ranks[k], v + n);
    out[k] = v[ranks[k]];
    from = ranks[k] + 1;
  }
}

// Below this size the selections over everything are as fast as the histogram.
constexpr std::size_t kHistogramFrom = 256;
constexpr int kMaxBuckets = 2048;

// The same order statistics for large v: B buckets on [min, max], bucket(x) =
// min(B − 1, ⌊(x − min)·scale⌋), scale = B / (max − min). Each operation rounds monotonically, so x ≤ y gives
// bucket(x) ≤ bucket(y): the element of sorted rank r lies in the bucket where the running count
// passes r, at rank r − (the count before that bucket) among its elements. One pass counts (four
// interleaved histograms, so that runs of equal buckets — neighbouring pixels — do not chain
// through one counter), one gathers the elements of the buckets that hold a rank, and the
// selections run there. v is not reordered.
template <typename T>
void orderStatistics(std::vector<T>& v, const std::size_t* ranks, std::size_t m, T* out) {
  const std::size_t n = v.size();
  if (n < kHistogramFrom) return selectRanks(v.data(), n, ranks, m, out);
  const T* x = v.data();
  T mn = x[0], mx = x[0];
#pragma omp simd reduction(min : mn) reduction(max : mx)
  for (std::size_t i = 0; i < n; ++i) {
    mn = minOf(mn, x[i]);
    mx = maxOf(mx, x[i]);
  }
  // About two elements a bucket, a power of two in [128, kMaxBuckets].
  const int buckets = static_cast<int>(std::clamp<std::size_t>(std::bit_floor(n / 2), 128, kMaxBuckets));
  const T scale = static_cast<T>(buckets) / (mx - mn);
  if (!(mx > mn) || !std::isfinite(scale)) return selectRanks(v.data(), n, ranks, m, out);
  const T top = static_cast<T>(buckets - 1);
  // The buckets in lanes first; the counting (scattered increments) reads them.
  thread_local std::vector<std::uint16_t> ids;  // a nested call below takes it over once this one has gathered
  ids.resize(n);
  std::uint16_t* id = ids.data();
  std::size_t i = 0;
#pragma omp simd
  for (i = 0; i < n; ++i) id[i] = static_cast<std::uint16_t>(static_cast<int>(minOf((x[i] - mn) * scale, top)));
  std::array<std::array<std::uint32_t, kMaxBuckets>, 4> counts;
  for (auto& c : counts) std::fill_n(c.begin(), buckets, 0u);
  for (i = 0; i + 4 <= n; i += 4)
    for (std::size_t l = 0; l < 4; ++l) ++counts[l][id[i + l]];
  for (; i < n; ++i) ++counts[0][id[i]];
  // Per rank: its bucket and its rank there. Ranks ascend, so one sweep over the buckets.
  constexpr std::size_t kMaxRanks = 8;
  std::array<int, kMaxRanks> of{};
  std::array<std::size_t, kMaxRanks> local{};
  std::array<std::uint8_t, kMaxBuckets> slot;
  std::fill_n(slot.begin(), buckets, std::uint8_t{0xFF});
  std::array<int, kMaxRanks> needed{};
  std::size_t n_needed = 0, before = 0, k = 0;
  for (int b = 0; b < buckets && k < m; ++b) {
    const std::size_t c = counts[0][static_cast<std::size_t>(b)] + counts[1][static_cast<std::size_t>(b)] +
                          counts[2][static_cast<std::size_t>(b)] + counts[3][static_cast<std::size_t>(b)];
    for (; k < m && ranks[k] < before + c; ++k) {
      of[k] = b;
      local[k] = ranks[k] - before;
      if (slot[static_cast<std::size_t>(b)] == 0xFF) {
        slot[static_cast<std::size_t>(b)] = static_cast<std::uint8_t>(n_needed);
        needed[n_needed++] = b;
      }
    }
    before += c;
  }
  std::array<std::vector<T>, kMaxRanks> gathered;
  for (std::size_t s = 0; s < n_needed; ++s) {
    const auto b = static_cast<std::size_t>(needed[s]);
    gathered[s].reserve(counts[0][b] + counts[1][b] + counts[2][b] + counts[3][b]);
  }
  for (i = 0; i < n; ++i) {
    const std::uint8_t s = slot[id[i]];
    if (s != 0xFF) gathered[s].push_back(x[i]);
  }
  // The ranks of one bucket are consecutive in ranks[].
  for (k = 0; k < m;) {
    std::size_t e = k;
    while (e < m && of[e] == of[k]) ++e;
    std::vector<T>& g = gathered[slot[static_cast<std::size_t>(of[k])]];
    // A bucket that holds much of v (points on a plane across the axis) is split again on its
    // own range.
    if (g.size() * 4 > n)
      orderStatistics(g, local.data() + k, e - k, out + k);
    else
      selectRanks(g.data(), g.size(), local.data() + k, e - k, out + k);
    k = e;
  }
}

template <typename T>
std::array<double, 3> percentilesOf(std::vector<T>& v, const std::array<double, 3>& qs) {
  const std::size_t n = v.size();
  std::array<std::size_t, 6> ranks{};  // i and j of each quantile, ascending (qs ascend)
  std::array<double, 3> pos{};
  for (std::size_t k = 0; k < 3; ++k) {
    pos[k] = qs[k] * static_cast<double>(n - 1);
    ranks[2 * k] = static_cast<std::size_t>(std::floor(pos[k]));
    ranks[2 * k + 1] = std::min(ranks[2 * k] + 1, n - 1);
  }
  // i[0] ≤ j[0] ≤ i[1] may fail (j[0] = i[0] + 1 > i[1] = i[0]): keep the list sorted.
  std::array<std::size_t, 6> sorted = ranks;
  std::sort(sorted.begin(), sorted.end());
  std::array<T, 6> value{};
  orderStatistics(v, sorted.data(), sorted.size(), value.data());
  const auto at = [&](std::size_t r) {
    return static_cast<double>(
        value[static_cast<std::size_t>(std::lower_bound(sorted.begin(), sorted.end(), r) - sorted.begin())]);
  };
  std::array<double, 3> out{};
  for (std::size_t k = 0; k < 3; ++k) {
    const double vi = at(ranks[2 * k]), vj = at(ranks[2 * k + 1]);
    out[k] = vi + (pos[k] - static_cast<double>(ranks[2 * k])) * (vj - vi);
  }
  return out;
}

}  // namespace

std::array<double, 3> percentiles3(std::vector<double>& v, const std::array<double, 3>& qs) { return percentilesOf(v, qs); }
std::array<double, 3> percentiles3(std::vector<float>& v, const std::array<double, 3>& qs) { return percentilesOf(v, qs); }

ObjectMemory::ObjectMemory(ObjectMemoryConfig config) : config_(config) {}

template <typename Keep>
std::size_t ObjectMemory::cluster(const Detection& d, const Frame& f, Keep&& keep) const {
  const int w = f.depth.width(), h = f.depth.height();
  const int x0 = std::max(0, static_cast<int>(std::floor(d.x0))), y0 = std::max(0, static_cast<int>(std::floor(d.y0)));
  const int x1 = std::min(w, static_cast<int>(std::ceil(d.x1))), y1 = std::min(h, static_cast<int>(std::ceil(d.y1)));
  if (x0 >= x1 || y0 >= y1) return 0;
  const float* depth = f.depth.data();
  const auto row = [&](int y) { return depth + static_cast<std::size_t>(y) * static_cast<std::size_t>(w); };
  if (!d.mask.empty() && d.mask_width == w && d.mask_height == h) {
    // A mask says which pixels are the object's: exactly its valid depth pixels, no band.
    std::size_t valid = 0;
    for (int y = y0; y < y1; ++y)
      for (int x = x0; x < x1; ++x)
        valid += d.mask[static_cast<std::size_t>(y) * static_cast<std::size_t>(w) + static_cast<std::size_t>(x)] && row(y)[x] > 0;
    if (static_cast<int>(valid) < config_.min_valid_pixels) return valid;
    for (int y = y0; y < y1; ++y)
      for (int x = x0; x < x1; ++x) {
        const float z = row(y)[x];
        if (!d.mask[static_cast<std::size_t>(y) * static_cast<std::size_t>(w) + static_cast<std::size_t>(x)] || !(z > 0))
          continue;
        keep(Vec3f(f.T_W_C * f.camera.unproject(Vec2f(static_cast<float>(x), static_cast<float>(y)), z)));
      }
    return valid;
  }
  // d_c: median valid depth of the central part of the box (all of it when the centre has none).
  // An integer x satisfies x ≥ a ⇔ x ≥ ⌈a⌉ and x < b ⇔ x < ⌈b⌉, so the central part is a range of
  // columns and rows.
  const double bw = d.x1 - d.x0, bh = d.y1 - d.y0, m = (1.0 - config_.center_fraction) / 2;
  const auto ceilInt = [](double a, int lo, int hi) {
    return static_cast<int>(std::clamp(std::ceil(a), double(lo), double(hi)));
  };
  const int cx0 = ceilInt(d.x0 + m * bw, x0, x1), cx1 = ceilInt(d.x1 - m * bw, x0, x1);
  const int cy0 = ceilInt(d.y0 + m * bh, y0, y1), cy1 = ceilInt(d.y1 - m * bh, y0, y1);
  std::vector<float> central;
  central.reserve(static_cast<std::size_t>(std::max(0, cx1 - cx0)) * static_cast<std::size_t>(std::max(0, cy1 - cy0)));
  std::size_t valid = 0;
  for (int y = y0; y < y1; ++y) {
    const float* r = row(y);
    int n = 0;
#pragma omp simd reduction(+ : n)
    for (int x = x0; x < x1; ++x) n += r[x] > 0;
    valid += static_cast<std::size_t>(n);
    if (y < cy0 || y >= cy1) continue;
    for (int x = cx0; x < cx1; ++x)
      if (r[x] > 0) central.push_back(r[x]);
  }
  if (static_cast<int>(valid) < config_.min_valid_pixels) return valid;
  if (central.empty())
    for (int y = y0; y < y1; ++y)
      for (int x = x0; x < x1; ++x)
        if (row(y)[x] > 0) central.push_back(row(y)[x]);
  const std::size_t mid = central.size() / 2;
  float median = 0;
  orderStatistics(central, &mid, 1, &median);
  const double dc = median;
  const double half = 0.5 * std::max(bw / f.camera.fx, bh / f.camera.fy) * dc;
  const double band = std::clamp(half, config_.depth_band_min_m, config_.depth_band_max_m);
  // The kept pixels in row-major order, back-projected (eq. 4).
  for (int y = y0; y < y1; ++y) {
    const float* r = row(y);
    for (int x = x0; x < x1; ++x) {
      if (!(r[x] > 0) || !(std::abs(r[x] - dc) <= band)) continue;
      const Vec3f p_C = f.camera.unproject(Vec2f(static_cast<float>(x), static_cast<float>(y)), r[x]);
      keep(Vec3f(f.T_W_C * p_C));
    }
  }
  return valid;
}

DetectionPoints ObjectMemory::clusterOf(const Detection& d, const Frame& f) const {
  DetectionPoints out;
  out.valid = cluster(d, f, [&](const Vec3f& p) { out.cluster_W.push_back(p.cast<double>()); });
  return out;
}

namespace {

// Merges entry e (one detection's) into `into`: point-weighted centroid, union of extents, the
// best score as weight (and, `relabel`, the label of the better-scoring side).
void mergeEntry(ObjectEntry& into, const ObjectEntry& e, bool relabel) {
  const double wa = static_cast<double>(into.points), wb = static_cast<double>(e.points);
  into.centroid_W = (wa * into.centroid_W + wb * e.centroid_W) / (wa + wb);
  into.extent_min_W = into.extent_min_W.cwiseMin(e.extent_min_W);
  into.extent_max_W = into.extent_max_W.cwiseMax(e.extent_max_W);
  if (relabel && e.weight > into.weight) into.label = e.label;
  into.weight = std::max(into.weight, e.weight);
  into.points += e.points;
  into.observations += e.observations;
  for (auto id : e.instances)
    if (std::find(into.instances.begin(), into.instances.end(), id) == into.instances.end()) into.instances.push_back(id);
  std::sort(into.instances.begin(), into.instances.end());
}

// 1 − Π (1 − s_v) over the views' best scores.
double noisyOr(const std::vector<std::pair<int, double>>& views) {
  double miss = 1;
  for (const auto& [v, s] : views) miss *= 1.0 - s;
  return 1.0 - miss;
}

}  // namespace

std::ptrdiff_t ObjectMemory::associated(const std::vector<ObjectEntry>& entries, const ObjectEntry& e) const {
  const bool any = config_.associate == "any";
  std::ptrdiff_t best = -1;
  double best_d = config_.merge_distance_m;
  for (std::size_t k = 0; k < entries.size(); ++k) {
    if (!any && entries[k].label != e.label) continue;
    const double dist = (entries[k].centroid_W - e.centroid_W).norm();
    if (dist < best_d) {
      best_d = dist;
      best = static_cast<std::ptrdiff_t>(k);
    }
  }
  return best;
}

void ObjectMemory::confirmOrHold(ObjectEntry e) {
  const bool relabel = config_.associate == "any";
  const std::ptrdiff_t o = associated(objects_, e);
  if (o >= 0) {  // an object already: the detection adds to it, whatever its score
    mergeEntry(objects_[static_cast<std::size_t>(o)], e, relabel);
    return;
  }
  const double score = e.weight;
  const std::ptrdiff_t t = associated(tentative_, e);
  if (t < 0) {
    if (score >= config_.detection_threshold) {
      objects_.push_back(std::move(e));
    } else {
      tentative_.push_back(std::move(e));
      tentative_views_.push_back({{view_, score}});
    }
    return;
  }
  const auto ti = static_cast<std::size_t>(t);
  ObjectEntry& held = tentative_[ti];
  auto& views = tentative_views_[ti];
  mergeEntry(held, e, relabel);
  if (views.back().first == view_)
    views.back().second = std::max(views.back().second, score);
  else
    views.emplace_back(view_, score);
  const double confirmed = noisyOr(views);
  held.weight = std::max(confirmed, score);
  if (score < config_.detection_threshold && static_cast<int>(views.size()) < config_.confirm_views) return;
  objects_.push_back(std::move(held));
  tentative_.erase(tentative_.begin() + t);
  tentative_views_.erase(tentative_views_.begin() + t);
}

int ObjectMemory::update(const std::vector<Detection>& detections, const Frame& frame) {
  ++view_;
  int used = 0;
  std::array<std::vector<float>, 3> axes;
  for (const Detection& d : detections) {
    if (config_.confirms() && d.score < config_.confirm_floor) continue;
    // clusterOf's points, kept per axis as the floats they are computed in (unprojected and moved
    // in float; clusterOf widens them to double exactly): the same order statistics, without
    // the array of double points and its three passes.
    for (auto& a : axes) a.clear();
    cluster(d, frame, [&](const Vec3f& p) {
      axes[0].push_back(p.x());
      axes[1].push_back(p.y());
      axes[2].push_back(p.z());
    });
    if (axes[0].empty()) continue;
    ObjectEntry e;
    e.label = d.label;
    e.weight = d.score;
    e.points = axes[0].size();
    e.observations = 1;
    if (d.instance >= 0) e.instances.push_back(d.instance);
    for (int a = 0; a < 3; ++a) {
      const auto [p10, p50, p90] = percentiles3(axes[static_cast<std::size_t>(a)], {0.1, 0.5, 0.9});
      e.centroid_W[a] = p50;
      e.extent_min_W[a] = p10;
      e.extent_max_W[a] = p90;
    }
    ++used;
    if (config_.confirms()) {
      confirmOrHold(std::move(e));
      continue;
    }
    // Merge into the nearest object of the same label (associate: any, of any label) within δ_merge.
    const std::ptrdiff_t best = associated(objects_, e);
    if (best < 0)
      objects_.push_back(std::move(e));
    else
      mergeEntry(objects_[static_cast<std::size_t>(best)], e, config_.associate == "any");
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
    b.hi[a] =
        std::min(grid.dims()[a] - 1, static_cast<int>(std::floor((o.centroid_W[a] + hx[a] - grid.origin_W()[a]) / vs - 0.5)));
  }
  return b;
}

// The number of bytes equal to value in labels[0, n).
std::size_t countEqual(const std::uint8_t* labels, std::size_t n, std::uint8_t value) {
  std::size_t c = 0;
#pragma omp simd reduction(+ : c)
  for (std::size_t x = 0; x < n; ++x) c += labels[x] == value;
  return c;
}

// The number of UNK voxels in the box (a scan of its labels row by row).
std::size_t countUnknown(const OccupancyGrid& grid, const ProxyBox& b) {
  if (b.empty()) return 0;
  const std::uint8_t* labels = grid.raw().data();
  const auto unk = static_cast<std::uint8_t>(VoxelState::kUnknown);
  const auto nx = static_cast<std::size_t>(b.hi.x() - b.lo.x() + 1);
  std::size_t n = 0;
  for (int z = b.lo.z(); z <= b.hi.z(); ++z)
    for (int y = b.lo.y(); y <= b.hi.y(); ++y) n += countEqual(labels + grid.linear({b.lo.x(), y, z}), nx, unk);
  return n;
}

// eq. 6–8 for one object, from the labels: each UNK voxel of the box (eq. 7), its centre
// (OccupancyGrid::center: origin + (index + ½)·s by one fused multiply-add per axis, y and z once
// a row) and its direction n_v = d / √(d·d), d = v − x_j, d·d = fma(d_z, d_z, fma(d_y, d_y,
// d_x·d_x)) (eq. 8).
ObjectProxy extractOne(const ObjectEntry& o, int j, const OccupancyGrid& grid, const ProxyBox& b, std::size_t n_unknown) {
  ObjectProxy p;
  p.object = j;
  p.weight = o.weight;
  if (b.empty()) return p;  // no voxel centre in the box
  const VoxelIndex home = grid.voxelAt(o.centroid_W);
  const std::uint8_t* labels = grid.raw().data();
  const auto unk = static_cast<std::uint8_t>(VoxelState::kUnknown);
  p.voxels.resize(n_unknown);
  p.centers_W.resize(n_unknown);
  p.normals_W.resize(n_unknown);
  const double s = grid.voxelSize();
  const Vec3d& og = grid.origin_W();
  std::size_t w = 0;
  for (int z = b.lo.z(); z <= b.hi.z(); ++z)
    for (int y = b.lo.y(); y <= b.hi.y(); ++y) {
      const std::uint8_t* row = labels + grid.linear({b.lo.x(), y, z});
      const double cy = std::fma(y + 0.5, s, og.y()), cz = std::fma(z + 0.5, s, og.z());
      const double dy = cy - o.centroid_W.y(), dz = cz - o.centroid_W.z();
      for (int x = b.lo.x(); x <= b.hi.x(); ++x) {
        if (row[x - b.lo.x()] != unk) continue;
        const double cx = std::fma(x + 0.5, s, og.x());
        const double dx = cx - o.centroid_W.x();
        const double len = std::sqrt(std::fma(dz, dz, std::fma(dy, dy, dx * dx)));
        p.voxels[w] = {x, y, z};
        p.centers_W[w] = Vec3d(cx, cy, cz);
        const bool at_centroid = x == home.x && y == home.y && z == home.z;
        p.normals_W[w] = at_centroid || len == 0 ? Vec3d::Zero() : Vec3d(dx / len, dy / len, dz / len);
        ++w;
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
  std::vector<std::int64_t> previous;
  const std::array<double, 7> geometry{grid.origin_W().x(),
                                       grid.origin_W().y(),
                                       grid.origin_W().z(),
                                       grid.voxelSize(),
                                       static_cast<double>(grid.dims().x()),
                                       static_cast<double>(grid.dims().y()),
                                       static_cast<double>(grid.dims().z())};
  const std::uint8_t* labels = grid.raw().data();
  const auto unk = static_cast<std::uint8_t>(VoxelState::kUnknown);
  for (std::size_t j = 0; j < memory.objects().size(); ++j) {
    const ObjectEntry& o = memory.objects()[j];
    const Key key{o.centroid_W.x(),   o.centroid_W.y(),   o.centroid_W.z(),   o.extent_min_W.x(),
                  o.extent_min_W.y(), o.extent_min_W.z(), o.extent_max_W.x(), o.extent_max_W.y(),
                  o.extent_max_W.z(), cfg.padding_m,      cfg.h_min_m,        cfg.h_max_m};
    const ProxyBox b = proxyBox(o, grid, cfg);
    const std::size_t n = countUnknown(grid, b);
    // The same object and grid geometry as at the last call: keep the voxels of its proxy that are
    // still UNK, in their order, with their centres and directions. A subset of the box's UNK
    // voxels of the same size is all of them, in the same order as a fresh extraction.
    ObjectProxy p;
    bool reused = false;
    std::int64_t same = -1;
    if (geometry == geometry_) {
      for (std::size_t i = 0; i < keys_.size() && !reused; ++i) {
        if (keys_[i] != key) continue;
        p = std::move(last_[i]);
        keys_[i][0] = std::numeric_limits<double>::quiet_NaN();  // taken (NaN equals nothing)
        std::size_t w = 0;
        for (std::size_t k = 0; k < p.voxels.size(); ++k) {
          if (labels[grid.linear(p.voxels[k])] != unk) continue;
          if (w != k) {  // (nothing to move before the first voxel that left UNK)
            p.voxels[w] = p.voxels[k];
            p.centers_W[w] = p.centers_W[k];
            p.normals_W[w] = p.normals_W[k];
          }
          ++w;
        }
        if (w == p.voxels.size()) same = static_cast<std::int64_t>(i);  // every voxel still UNK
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
      same = -1;
    }
    keys.push_back(key);
    out.push_back(std::move(p));
    previous.push_back(same);
  }
  keys_ = std::move(keys);
  geometry_ = geometry;
  last_ = std::move(out);
  previous_ = std::move(previous);
  return last_;
}

}  // namespace occamview
