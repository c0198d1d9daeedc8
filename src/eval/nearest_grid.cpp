#include "nearest_grid.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <nanoflann.hpp>
#include <string>

#include "occamview/core/error.h"
#include "occamview/core/threads.h"

namespace occamview {

namespace {

// The nearest point, starting from a candidate (or none): the tree visits only what may hold a
// point nearer than the best so far.
struct NearestFrom {
  float best_d2;
  std::uint32_t best;
  std::size_t size() const { return 1; }
  bool full() const { return true; }
  float worstDist() const { return best_d2; }
  bool addPoint(float d2, std::uint32_t index) {
    if (d2 < best_d2) {
      best_d2 = d2;
      best = index;
    }
    return true;
  }
};

struct CloudAdaptor {
  const std::vector<Vec3f>* pts;
  std::size_t kdtree_get_point_count() const { return pts->size(); }
  float kdtree_get_pt(std::size_t i, std::size_t d) const { return (*pts)[i][static_cast<int>(d)]; }
  template <class B>
  bool kdtree_get_bbox(B&) const {
    return false;
  }
};
using KdTree =
    nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<float, CloudAdaptor>, CloudAdaptor, 3, std::uint32_t>;

// nanoflann's L2_Simple_Adaptor::evalMetric, operation for operation.
inline float squaredDistance(const Vec3f& q, const Vec3f& p) {
  const float dx = q.x() - p.x(), dy = q.y() - p.y(), dz = q.z() - p.z();
  float r = 0;
  r += dx * dx;
  r += dy * dy;
  r += dz * dz;
  return r;
}

// A grid coordinate (in cells from the origin) → the index of its cell on an axis of n cells,
// clamped into the grid: a coordinate outside is in the nearest cell.
inline int cellIndex(float v, int n) { return v < 0 ? 0 : (v >= static_cast<float>(n) ? n - 1 : static_cast<int>(v)); }

}  // namespace

struct PointTree::Impl {
  explicit Impl(std::vector<Vec3f> p)
      : points(std::move(p)), adaptor{&points}, tree(3, adaptor, nanoflann::KDTreeSingleIndexAdaptorParams(16)) {}
  std::vector<Vec3f> points;
  CloudAdaptor adaptor;
  KdTree tree;
};

PointTree::PointTree(std::vector<Vec3f> points) : impl_(std::make_unique<Impl>(std::move(points))) {}
PointTree::~PointTree() = default;

std::size_t PointTree::knn(const Vec3f& q, std::size_t k, std::uint32_t* idx, float* d2) const {
  return impl_->tree.knnSearch(q.data(), k, idx, d2);
}

void PointTree::nearestFrom(const Vec3f& q, float* best_d2, std::uint32_t* best) const {
  NearestFrom r{*best_d2, *best};
  if (!impl_->points.empty()) impl_->tree.findNeighbors(r, q.data(), nanoflann::SearchParams());
  *best_d2 = r.best_d2;
  *best = r.best;
}

NearestGrid::NearestGrid(const std::vector<Vec3f>& points, float cell_m) {
  if (points.empty()) return;
  for (std::size_t i = 0; i < points.size(); ++i)
    if (!points[i].allFinite()) throw ConfigError("nearest-neighbour search: point " + std::to_string(i) + " is not finite");
  Vec3f lo = points.front(), hi = points.front();
  for (const Vec3f& p : points) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  const Vec3f extent = (hi - lo).cwiseMax(1e-6f);
  cell_ = cell_m > 0 ? cell_m : kDefaultCell;
  // A larger cell where the default would make too many: the grid stays within kMaxCells.
  const auto cells = [&](float h) {
    return (std::floor(extent.x() / h) + 1) * (std::floor(extent.y() / h) + 1) * (std::floor(extent.z() / h) + 1);
  };
  while (cells(cell_) > static_cast<float>(kMaxCells)) cell_ *= 1.25f;
  inv_cell_ = 1 / cell_;
  origin_ = lo;
  nx_ = static_cast<int>(std::floor(extent.x() * inv_cell_)) + 1;
  ny_ = static_cast<int>(std::floor(extent.y() * inv_cell_)) + 1;
  nz_ = static_cast<int>(std::floor(extent.z() * inv_cell_)) + 1;
  const std::size_t n_cells = static_cast<std::size_t>(nx_) * static_cast<std::size_t>(ny_) * static_cast<std::size_t>(nz_);
  std::vector<std::uint32_t> cell_of(points.size());
  start_.assign(n_cells + 1, 0);
  for (std::size_t i = 0; i < points.size(); ++i) {
    const Vec3f g = (points[i] - origin_) * inv_cell_;
    const int x = cellIndex(g.x(), nx_), y = cellIndex(g.y(), ny_), z = cellIndex(g.z(), nz_);
    cell_of[i] =
        static_cast<std::uint32_t>((static_cast<std::size_t>(z) * static_cast<std::size_t>(ny_) + static_cast<std::size_t>(y)) *
                                       static_cast<std::size_t>(nx_) +
                                   static_cast<std::size_t>(x));
    ++start_[cell_of[i] + 1];
  }
  for (std::size_t c = 0; c < n_cells; ++c) start_[c + 1] += start_[c];
  sorted_.resize(points.size());
  index_.resize(points.size());
  std::vector<std::uint32_t> fill(start_.begin(), start_.end() - 1);
  for (std::size_t i = 0; i < points.size(); ++i) {
    const std::uint32_t at = fill[cell_of[i]]++;
    sorted_[at] = points[i];
    index_[at] = static_cast<std::uint32_t>(i);
  }
  // Cells with a point in their 3×3×3 block: the occupancy dilated along x, then y, then z.
  near_.assign(n_cells, 0);
  for (std::size_t c = 0; c < n_cells; ++c) near_[c] = start_[c + 1] > start_[c];
  const auto dilate = [&](std::size_t stride, int n_axis, std::size_t axis_of) {
    std::vector<std::uint8_t> out(n_cells);
    for (std::size_t c = 0; c < n_cells; ++c) {
      const int a = static_cast<int>((c / axis_of) % static_cast<std::size_t>(n_axis));
      out[c] = near_[c] | (a > 0 ? near_[c - stride] : 0) | (a + 1 < n_axis ? near_[c + stride] : 0);
    }
    near_ = std::move(out);
  };
  const auto sx = std::size_t{1}, sy = static_cast<std::size_t>(nx_), sz = sy * static_cast<std::size_t>(ny_);
  dilate(sx, nx_, sx);
  dilate(sy, ny_, sy);
  dilate(sz, nz_, sz);
}

NearestGrid::~NearestGrid() = default;

const PointTree& NearestGrid::tree() const {
  std::call_once(tree_once_, [this] {
    std::vector<Vec3f> original(sorted_.size());  // the constructor's order: the tree's indices are its
    for (std::size_t k = 0; k < sorted_.size(); ++k) original[index_[k]] = sorted_[k];
    tree_ = std::make_unique<PointTree>(std::move(original));
  });
  return *tree_;
}

bool NearestGrid::ringSearch(const Vec3f& q, float* best_d2, std::uint32_t* best) const {
  *best_d2 = std::numeric_limits<float>::infinity();
  if (!q.allFinite()) return false;  // (distances() answers NaN)
  const Vec3f g = (q - origin_) * inv_cell_;
  // The query's cell (a query outside searches from the nearest cells).
  const int cx = cellIndex(g.x(), nx_), cy = cellIndex(g.y(), ny_), cz = cellIndex(g.z(), nz_);
  float bd2 = std::numeric_limits<float>::infinity();
  std::uint32_t bi = 0;
  // No point in the block around the cell: the rings would rarely settle it; the tree answers.
  if (!near_[(static_cast<std::size_t>(cz) * static_cast<std::size_t>(ny_) + static_cast<std::size_t>(cy)) *
                 static_cast<std::size_t>(nx_) +
             static_cast<std::size_t>(cx)])
    return false;
  bool settled = false;
  const auto nxs = static_cast<std::size_t>(nx_), nys = static_cast<std::size_t>(ny_);
  // The squared distance from q to cell k's slab on one axis (0 inside it).
  const auto axisGap = [&](float qa, float oa, int k) {
    const float c0 = oa + static_cast<float>(k) * cell_, c1 = c0 + cell_;
    const float d = qa < c0 ? c0 - qa : (qa > c1 ? qa - c1 : 0.f);
    return d * d;
  };
  for (int r = 0; r <= kMaxRing; ++r) {
    const int x0 = std::max(cx - r, 0), x1 = std::min(cx + r, nx_ - 1), y0 = std::max(cy - r, 0), y1 = std::min(cy + r, ny_ - 1),
              z0 = std::max(cz - r, 0), z1 = std::min(cz + r, nz_ - 1);
    for (int z = z0; z <= z1; ++z) {
      const float gz = axisGap(q.z(), origin_.z(), z);
      if (gz > bd2) continue;
      const bool z_shell = z == cz - r || z == cz + r;
      for (int y = y0; y <= y1; ++y) {
        const float gy = gz + axisGap(q.y(), origin_.y(), y);
        if (gy > bd2) continue;
        const bool yz_shell = z_shell || y == cy - r || y == cy + r;
        const std::size_t row = (static_cast<std::size_t>(z) * nys + static_cast<std::size_t>(y)) * nxs;
        for (int x = x0; x <= x1; ++x) {
          if (!yz_shell && x != cx - r && x != cx + r) continue;  // searched in an earlier ring
          if (gy + axisGap(q.x(), origin_.x(), x) > bd2) continue;
          const std::size_t c = row + static_cast<std::size_t>(x);
          for (std::uint32_t k = start_[c]; k < start_[c + 1]; ++k) {
            const float d2 = squaredDistance(q, sorted_[k]);
            if (d2 < bd2) {
              bd2 = d2;
              bi = k;
            }
          }
        }
      }
    }
    // Every point not yet searched lies beyond one of the block's faces that has cells behind it.
    float bound = std::numeric_limits<float>::infinity();
    if (x0 > 0) bound = std::min(bound, q.x() - (origin_.x() + static_cast<float>(x0) * cell_));
    if (x1 < nx_ - 1) bound = std::min(bound, origin_.x() + static_cast<float>(x1 + 1) * cell_ - q.x());
    if (y0 > 0) bound = std::min(bound, q.y() - (origin_.y() + static_cast<float>(y0) * cell_));
    if (y1 < ny_ - 1) bound = std::min(bound, origin_.y() + static_cast<float>(y1 + 1) * cell_ - q.y());
    if (z0 > 0) bound = std::min(bound, q.z() - (origin_.z() + static_cast<float>(z0) * cell_));
    if (z1 < nz_ - 1) bound = std::min(bound, origin_.z() + static_cast<float>(z1 + 1) * cell_ - q.z());
    // Settled when the best is nearer than that bound by more than the rounding of either (10 µm
    // and a relative 2e-6: a float distance's and a face coordinate's error are far below both).
    const float b = bound - 1e-5f;
    if (std::isinf(bound) || (b > 0 && bd2 * (1 + 2e-6f) < b * b)) {
      settled = !std::isinf(bd2);  // (no point at all cannot happen in a grid that has points)
      break;
    }
  }
  *best_d2 = bd2;
  *best = bi;
  return settled;
}

std::vector<float> NearestGrid::distances(const std::vector<Vec3f>& queries, int threads, std::vector<std::uint32_t>* nearest,
                                          std::size_t* fallbacks) const {
  std::vector<float> d(queries.size(), std::numeric_limits<float>::quiet_NaN());
  if (nearest) nearest->assign(queries.size(), 0);
  if (fallbacks) *fallbacks = 0;
  if (sorted_.empty() || queries.empty()) return d;
  const long n = static_cast<long>(queries.size());
  const int nth = resolveThreads(threads);
  // The rings first; what they leave unsettled keeps their best candidate (or none).
  std::vector<float> cand_d2(queries.size());
  std::vector<std::uint32_t> cand(queries.size());
  std::vector<std::uint8_t> settled(queries.size(), 0);
#pragma omp parallel for schedule(static, 1024) num_threads(nth)
  for (long i = 0; i < n; ++i) {
    const auto k = static_cast<std::size_t>(i);
    settled[k] = ringSearch(queries[k], &cand_d2[k], &cand[k]);
    if (!settled[k]) continue;
    d[k] = std::sqrt(cand_d2[k]);
    if (nearest) (*nearest)[k] = index_[cand[k]];
  }
  // The rest by the tree, in the order of their cells (neighbours in a row share the tree's
  // paths), each from the rings' best candidate where they found one.
  std::vector<std::pair<std::size_t, std::uint32_t>> rest;  // (cell, query)
  for (std::size_t k = 0; k < queries.size(); ++k) {
    if (settled[k] || !queries[k].allFinite()) continue;  // a non-finite query stays NaN
    const Vec3f g = (queries[k] - origin_) * inv_cell_;
    const auto cell = [](float v, int m) { return static_cast<std::size_t>(cellIndex(v, m)); };
    rest.emplace_back(
        (cell(g.z(), nz_) * static_cast<std::size_t>(ny_) + cell(g.y(), ny_)) * static_cast<std::size_t>(nx_) + cell(g.x(), nx_),
        static_cast<std::uint32_t>(k));
  }
  if (fallbacks) *fallbacks = rest.size();
  if (rest.empty()) return d;
  std::sort(rest.begin(), rest.end());
  const PointTree& t = tree();
  const long m = static_cast<long>(rest.size());
#pragma omp parallel for schedule(static, 256) num_threads(nth)
  for (long j = 0; j < m; ++j) {
    const std::size_t k = rest[static_cast<std::size_t>(j)].second;
    float d2 = cand_d2[k];
    std::uint32_t at = std::isinf(d2) ? 0 : index_[cand[k]];
    t.nearestFrom(queries[k], &d2, &at);
    d[k] = std::sqrt(d2);
    if (nearest) (*nearest)[k] = at;
  }
  return d;
}

}  // namespace occamview
