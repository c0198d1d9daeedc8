#include "occamview/planning/collision_checker.h"

#include <algorithm>
#include <cmath>

#include "occamview/core/error.h"

namespace occamview {

namespace {
double boxDistance(const Vec3d& p, const Vec3d& lo, const Vec3d& hi) {
  const Vec3d d = (lo - p).cwiseMax(p - hi).cwiseMax(Vec3d::Zero());
  return d.norm();
}
}  // namespace

CollisionChecker::CollisionChecker(const OccupancyGrid& grid, CollisionConfig config, const Vec3d& start_W)
    : grid_(grid), config_(config), start_W_(start_W) {
  if (!(config_.clearance_m >= 0.0)) throw ConfigError("planner: clearance_m must be >= 0");
  if (!(config_.check_step_voxels > 0.0)) throw ConfigError("planner: check_step_voxels must be > 0");
}

bool CollisionChecker::isObstacle(const VoxelIndex& v) const {
  const VoxelState s = grid_.state(v);  // outside reads unknown
  if (s == VoxelState::kOccupied) return true;
  if (s != VoxelState::kUnknown) return false;
  const double s_m = grid_.voxelSize();
  const Vec3d lo = grid_.corner(v);
  return boxDistance(start_W_, lo, lo + Vec3d::Constant(s_m)) > config_.start_unknown_exempt_m;
}

double CollisionChecker::clearance(const Vec3d& p) const {
  const double c = config_.clearance_m;
  const VoxelIndex a = grid_.voxelAt(Vec3d(p - Vec3d::Constant(c)));
  const VoxelIndex b = grid_.voxelAt(Vec3d(p + Vec3d::Constant(c)));
  double best = c;
  const double s = grid_.voxelSize();
  for (int z = a.z; z <= b.z; ++z) {
    for (int y = a.y; y <= b.y; ++y) {
      for (int x = a.x; x <= b.x; ++x) {
        const VoxelIndex v{x, y, z};
        if (!isObstacle(v)) continue;
        const Vec3d lo = grid_.corner(v);
        best = std::min(best, boxDistance(p, lo, lo + Vec3d::Constant(s)));
        if (best == 0.0) return 0.0;
      }
    }
  }
  return best;
}

bool CollisionChecker::segmentFree(const Vec3d& a, const Vec3d& b) const {
  const double len = (b - a).norm();
  const double step = config_.check_step_voxels * grid_.voxelSize();
  const int n = std::max(1, static_cast<int>(std::ceil(len / step)));
  for (int i = 0; i <= n; ++i) {
    if (!pointFree(a + (b - a) * (static_cast<double>(i) / n))) return false;
  }
  return true;
}

std::optional<Vec3d> CollisionChecker::nearestFree(const Vec3d& p, double max_radius_m) const {
  const VoxelIndex c = grid_.voxelAt(p);
  const int R = static_cast<int>(std::ceil(max_radius_m / grid_.voxelSize()));
  for (int r = 0; r <= R; ++r) {
    std::optional<Vec3d> best;
    double best_d = 1e300;
    // The shell of Chebyshev radius r, scanned in a fixed order; the Euclidean-nearest free
    // centre of the first non-empty shell wins (ties: first in scan order).
    for (int dz = -r; dz <= r; ++dz) {
      for (int dy = -r; dy <= r; ++dy) {
        for (int dx = -r; dx <= r; ++dx) {
          if (std::max({std::abs(dx), std::abs(dy), std::abs(dz)}) != r) continue;
          const Vec3d q = grid_.center({c.x + dx, c.y + dy, c.z + dz});
          const double d = (q - p).squaredNorm();
          if (d < best_d && pointFree(q)) {
            best_d = d;
            best = q;
          }
        }
      }
    }
    if (best) return best;
  }
  return std::nullopt;
}

PlanStatus endpointStatus(const CollisionChecker& cc, const Vec3d& start, const Vec3d& goal) {
  if (!cc.pointFree(start)) return PlanStatus::kStartBlocked;
  if (!cc.pointFree(goal)) return PlanStatus::kGoalBlocked;
  return PlanStatus::kSuccess;
}

}  // namespace occamview
