#pragma once
// Exact nearest-neighbour distances for the evaluation's point sets: a uniform grid of cells,
// searched ring by ring around the query's cell where a point lies in its 3×3×3 block, and a k-d
// tree (nanoflann) for the queries the rings do not settle (those far from every point: a GT
// sample of a surface the map has not reached). The squared distance of a pair is computed as
// nanoflann computes it (float, (dx² + dy²) + dz²), so a distance is bit for bit the one a k-d
// tree search returns.

#include <cstdint>
#include <memory>
#include <mutex>
#include <vector>

#include "occamview/core/pose.h"

namespace occamview {

/// A k-d tree (nanoflann, leaves of 16) over a copy of a point set.
class PointTree {
 public:
  explicit PointTree(std::vector<Vec3f> points);
  ~PointTree();
  PointTree(const PointTree&) = delete;
  PointTree& operator=(const PointTree&) = delete;
  /// The k nearest points (nearest first): how many were found (≤ k), their indices and squared
  /// distances into idx[0..) and d2[0..).
  std::size_t knn(const Vec3f& q, std::size_t k, std::uint32_t* idx, float* d2) const;
  /// The nearest point, from a candidate (*best_d2, *best; *best_d2 = +inf for none): replaced
  /// only by a point strictly nearer.
  void nearestFrom(const Vec3f& q, float* best_d2, std::uint32_t* best) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

class NearestGrid {
 public:
  /// A grid over `points` (copied; reordered by cell inside). `cell_m` ≤ 0 picks the side from
  /// the points' spread (kDefaultCell unless the grid would have over kMaxCells cells). A point
  /// that is not finite is a ConfigError naming it.
  explicit NearestGrid(const std::vector<Vec3f>& points, float cell_m = 0);
  ~NearestGrid();
  NearestGrid(const NearestGrid&) = delete;
  NearestGrid& operator=(const NearestGrid&) = delete;

  std::size_t size() const { return index_.size(); }
  float cell() const { return cell_; }

  /// For every query: the distance to its nearest point (NaN for all when there are no points)
  /// and, when `nearest` is given, that point's index in the constructor's order (one of them
  /// where several are equally near). A query that is not finite gets NaN. Each query is written
  /// to its own slot, so nothing depends on `threads` (0: OpenMP's default). `fallbacks`: how many
  /// queries the tree answered. Safe to call from several threads at once.
  std::vector<float> distances(const std::vector<Vec3f>& queries, int threads, std::vector<std::uint32_t>* nearest = nullptr,
                               std::size_t* fallbacks = nullptr) const;

  static constexpr float kDefaultCell = 0.05f;  ///< m: a few evaluation points per surface cell
  static constexpr std::size_t kMaxCells = std::size_t{1} << 23;
  static constexpr int kMaxRing = 2;  ///< rings searched before the tree answers

 private:
  // Whether the rings settle q; if so its squared distance and point (sorted order).
  bool ringSearch(const Vec3f& q, float* best_d2, std::uint32_t* best) const;
  const PointTree& tree() const;

  float cell_ = kDefaultCell, inv_cell_ = 1 / kDefaultCell;
  Vec3f origin_ = Vec3f::Zero();
  int nx_ = 0, ny_ = 0, nz_ = 0;
  std::vector<std::uint32_t> start_;  // CSR: cell c holds sorted points [start_[c], start_[c + 1])
  std::vector<Vec3f> sorted_;         // the points in cell order
  std::vector<std::uint8_t> near_;    // per cell: a point in it or one of its 26 neighbours
  std::vector<std::uint32_t> index_;  // sorted position → constructor index
  mutable std::once_flag tree_once_;  // the tree is built by the first query the rings leave
  mutable std::unique_ptr<PointTree> tree_;
};

}  // namespace occamview
