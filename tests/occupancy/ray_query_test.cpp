#include "occamview/occupancy/ray_query.h"

#include <gtest/gtest.h>

#include <random>

using namespace occamview;

namespace {

// Exact reference: the segment's parameter interval inside a voxel box (slab test).
bool segmentBox(const Vec3d& a, const Vec3d& b, const Vec3d& lo, const Vec3d& hi, double& t_in) {
  double t0 = 0, t1 = 1;
  const Vec3d d = b - a;
  for (int k = 0; k < 3; ++k) {
    if (d[k] == 0) {
      if (a[k] < lo[k] || a[k] > hi[k]) return false;
      continue;
    }
    double ta = (lo[k] - a[k]) / d[k], tb = (hi[k] - a[k]) / d[k];
    if (ta > tb) std::swap(ta, tb);
    t0 = std::max(t0, ta);
    t1 = std::min(t1, tb);
  }
  t_in = t0;
  // A positive-length piece of the segment lies in the box; exact edge/corner crossings give a
  // length of rounding noise (~1e-17), which is "touching", not passing through.
  return t1 - t0 > 1e-10;
}

std::optional<VoxelIndex> reference(const OccupancyGrid& g, const Vec3d& o, const VoxelIndex& target) {
  const VoxelIndex own = g.voxelAt(o);
  const Vec3d b = g.center(target);
  std::optional<VoxelIndex> best;
  double best_t = 2;
  for (std::size_t i = 0; i < g.numVoxels(); ++i) {
    if (g.stateLinear(i) != VoxelState::kOccupied) continue;
    const VoxelIndex v = g.fromLinear(i);
    if (v == own || v == target) continue;
    double t;
    const Vec3d lo = g.corner(v);
    if (segmentBox(o, b, lo, lo + Vec3d::Constant(g.voxelSize()), t) && t < best_t) {
      best_t = t;
      best = v;
    }
  }
  return best;
}

// A free grid with `boxes` boxes and slabs (sides 1..max_side voxels; every third unknown, the
// others occupied) and `singles` lone occupied voxels.
OccupancyGrid roomLikeGrid(const Vec3d& origin, const Vec3i& dims, std::mt19937& rng, int max_side, int boxes, int singles) {
  OccupancyGrid g(origin, dims, OccupancyGridConfig{});
  std::uniform_int_distribution<int> X(0, dims.x() - 1), Y(0, dims.y() - 1), Z(0, dims.z() - 1), L(1, max_side);
  for (std::size_t i = 0; i < g.numVoxels(); ++i) g.set(g.fromLinear(i), VoxelState::kFree);
  for (int b = 0; b < boxes; ++b) {
    const VoxelIndex c{X(rng), Y(rng), Z(rng)};
    const int lx = L(rng), ly = L(rng), lz = L(rng);
    const auto state = b % 3 == 2 ? VoxelState::kUnknown : VoxelState::kOccupied;
    for (int z = c.z; z < std::min(c.z + lz, dims.z()); ++z)
      for (int y = c.y; y < std::min(c.y + ly, dims.y()); ++y)
        for (int x = c.x; x < std::min(c.x + lx, dims.x()); ++x) g.set({x, y, z}, state);
  }
  for (int k = 0; k < singles; ++k) g.set({X(rng), Y(rng), Z(rng)}, VoxelState::kOccupied);
  return g;
}

}  // namespace

TEST(RayQuery, AgreesWithExactSegmentBoxReferenceIncludingGrazingRays) {
  Aabb b;
  b.min = Vec3f(0, 0, 0);
  b.max = Vec3f(0.8f, 0.7f, 0.6f);  // 16 x 14 x 12 voxels
  OccupancyGrid g(b);
  std::mt19937 rng(12);
  std::uniform_real_distribution<double> U(0, 1);
  for (std::size_t i = 0; i < g.numVoxels(); ++i) {
    const double r = U(rng);
    g.set(g.fromLinear(i), r < 0.06 ? VoxelState::kOccupied : r < 0.5 ? VoxelState::kFree : VoxelState::kUnknown);
  }
  const Vec3i dims = g.dims();
  std::uniform_int_distribution<int> X(0, dims.x() - 1), Y(0, dims.y() - 1), Z(0, dims.z() - 1);
  const double s = g.voxelSize();
  int blocked = 0, visible = 0;
  for (int k = 0; k < 6000; ++k) {
    Vec3d o;
    if (k % 3 == 0) {
      // Grazing: start within 1e-7 m of a voxel corner, edge or face.
      o = g.corner({X(rng), Y(rng), Z(rng)});
      for (int a = 0; a < 3; ++a) {
        const int mode = static_cast<int>(rng() % 3);
        if (mode == 1)
          o[a] += 1e-7;
        else if (mode == 2)
          o[a] += s / 2;
      }
    } else if (k % 3 == 1) {
      o = Vec3d(U(rng) * 1.2 - 0.2, U(rng) * 1.1 - 0.2, U(rng) * 1.0 - 0.2);  // may start outside
    } else {
      o = g.origin_W() + Vec3d(U(rng) * dims.x(), U(rng) * dims.y(), U(rng) * dims.z()) * s;
    }
    VoxelIndex t{X(rng), Y(rng), Z(rng)};
    if (k % 5 == 0) {  // axis-aligned rays along voxel rows (the target centre lies on them)
      const VoxelIndex ov = g.voxelAt(o);
      if (g.inBounds(ov)) {
        o = g.center(ov);
        t = ov;
        (k % 2 ? t.x : t.y) = X(rng) % (k % 2 ? dims.x() : dims.y());
      }
    }
    const auto fast = firstOccupied(g, o, t);
    const auto ref = reference(g, o, t);
    ASSERT_EQ(fast.has_value(), ref.has_value())
        << "ray " << k << " from " << o.transpose() << " to " << t.x << "," << t.y << "," << t.z << " ref " << (ref ? ref->x : -1)
        << "," << (ref ? ref->y : -1) << "," << (ref ? ref->z : -1) << " own " << g.voxelAt(o).x << "," << g.voxelAt(o).y << ","
        << g.voxelAt(o).z;
    if (fast) {
      ASSERT_EQ(*fast, *ref) << "ray " << k;
      ++blocked;
    } else {
      ++visible;
    }
  }
  EXPECT_GT(blocked, 500);
  EXPECT_GT(visible, 500);
}

TEST(RayQuery, ContractEndpointsAndUnknown) {
  Aabb b;
  b.min = Vec3f(0, 0, 0);
  b.max = Vec3f(1, 0.1f, 0.1f);  // one row of 20 voxels
  OccupancyGrid g(b);
  const Vec3d origin = g.center({0, 0, 0});
  g.set({0, 0, 0}, VoxelState::kOccupied);   // the camera's own voxel never blocks
  g.set({10, 0, 0}, VoxelState::kOccupied);  // the target itself never blocks
  EXPECT_TRUE(isVisible(g, origin, {10, 0, 0}));
  g.set({5, 1 - 1, 0}, VoxelState::kUnknown);  // unknown never blocks
  EXPECT_TRUE(isVisible(g, origin, {9, 0, 0}));
  g.set({4, 0, 0}, VoxelState::kOccupied);
  EXPECT_FALSE(isVisible(g, origin, {9, 0, 0}));
  EXPECT_EQ(*firstOccupied(g, origin, {19, 0, 0}), (VoxelIndex{4, 0, 0}));
  EXPECT_TRUE(isVisible(g, origin, {3, 0, 0}));
  // From outside the grid: the outside part passes, the inside blocks.
  EXPECT_FALSE(isVisible(g, Vec3d(-1.0, 0.05, 0.05), {9, 0, 0}));
}

TEST(RayQuery, SameVoxelsAsTraverseSegmentOnRoomLikeGridsAndTies) {
  // firstOccupied has its own branch-free copy of the DDA; it must stop where a walk with
  // traverseSegment stops, including rays between voxel centres and along diagonals (exact ties).
  std::mt19937 rng(31);
  long blocked = 0, total = 0;
  for (const Vec3i& dims : {Vec3i(70, 53, 37), Vec3i(23, 90, 17)}) {
    OccupancyGrid g = roomLikeGrid(Vec3d(-0.3, 0.2, -0.1), dims, rng, 9, 14, 40);
    std::uniform_int_distribution<int> X(0, dims.x() - 1), Y(0, dims.y() - 1), Z(0, dims.z() - 1);
    const double s = g.voxelSize();
    std::uniform_real_distribution<double> U(0, 1);
    for (int k = 0; k < 20000; ++k) {
      Vec3d o;
      const int mode = k % 4;
      if (mode == 0) {
        o = g.center({X(rng), Y(rng), Z(rng)});
      } else if (mode == 1) {
        o = g.corner({X(rng), Y(rng), Z(rng)});
        for (int a = 0; a < 3; ++a) o[a] += static_cast<double>(rng() % 3) * s / 2;
      } else if (mode == 2) {
        o = g.origin_W() + Vec3d(U(rng) * dims.x(), U(rng) * dims.y(), U(rng) * dims.z()) * s;
      } else {
        o = g.origin_W() +
            Vec3d(U(rng) * 1.4 - 0.2, U(rng) * 1.4 - 0.2, U(rng) * 1.4 - 0.2).cwiseProduct(dims.cast<double>()) * s;
      }
      VoxelIndex t{X(rng), Y(rng), Z(rng)};
      if (k % 7 == 0) {  // diagonals through voxel centres: ties on two or three axes at once
        const VoxelIndex ov = g.voxelAt(o);
        const int n = 1 + static_cast<int>(rng() % 30);
        t = {ov.x + n, ov.y + (k % 2 ? n : -n), ov.z + (k % 3 ? n : 0)};
        if (!g.inBounds(t)) continue;
        o = g.center(ov);
      }
      const VoxelIndex own = g.voxelAt(o);
      std::optional<VoxelIndex> walk;
      traverseSegment(g, o, g.center(t), [&](const VoxelIndex& v, double) {
        if (v == t) return false;
        if (v != own && g.state(v) == VoxelState::kOccupied) {
          walk = v;
          return false;
        }
        return true;
      });
      const auto fast = firstOccupied(g, o, t);
      ASSERT_EQ(walk.has_value(), fast.has_value()) << "ray " << k << " from " << o.transpose();
      if (walk) {
        ASSERT_EQ(*walk, *fast) << "ray " << k;
        ++blocked;
      }
      ++total;
    }
  }
  EXPECT_GT(blocked, total / 10);
  EXPECT_LT(blocked, total * 9 / 10);
}

TEST(RayQuery, VisibleFromEqualsIsVisibleForEveryTargetOfABatch) {
  // The interleaved walks must answer each target as isVisible does, whatever the batch size
  // (lanes refilled, lanes left inert), for origins inside and outside the grid, on voxel
  // centres and corners, and for diagonal rays with exact ties.
  std::mt19937 rng(77);
  long blocked = 0, total = 0;
  for (const Vec3i& dims : {Vec3i(61, 47, 29), Vec3i(19, 83, 23)}) {
    OccupancyGrid g = roomLikeGrid(Vec3d(0.15, -0.4, 0.05), dims, rng, 8, 12, 60);
    std::uniform_int_distribution<int> X(0, dims.x() - 1), Y(0, dims.y() - 1), Z(0, dims.z() - 1);
    const double s = g.voxelSize();
    std::uniform_real_distribution<double> U(0, 1);
    for (int trial = 0; trial < 120; ++trial) {
      Vec3d o;
      switch (trial % 4) {
        case 0:
          o = g.center({X(rng), Y(rng), Z(rng)});
          break;
        case 1:
          o = g.corner({X(rng), Y(rng), Z(rng)});
          break;
        case 2:
          o = g.origin_W() + Vec3d(U(rng) * dims.x(), U(rng) * dims.y(), U(rng) * dims.z()) * s;
          break;
        default:
          o = g.origin_W() +
              Vec3d(U(rng) * 1.4 - 0.2, U(rng) * 1.4 - 0.2, U(rng) * 1.4 - 0.2).cwiseProduct(dims.cast<double>()) * s;
      }
      const std::size_t n = std::vector<std::size_t>{0, 1, 3, 4, 5, 9, 257, 1000}[static_cast<std::size_t>(trial) % 8];
      std::vector<VoxelIndex> targets;
      const VoxelIndex ov = g.voxelAt(o);
      while (targets.size() < n) {
        VoxelIndex t{X(rng), Y(rng), Z(rng)};
        if (targets.size() % 5 == 1) {  // diagonals through voxel centres (ties on two or three axes)
          const int m = 1 + static_cast<int>(rng() % 20);
          const VoxelIndex d{ov.x + m, ov.y + (targets.size() % 2 ? m : -m), ov.z + (targets.size() % 3 ? m : 0)};
          if (g.inBounds(d)) t = d;
        }
        if (targets.size() % 11 == 3 && g.inBounds(ov)) t = ov;  // the camera's own voxel
        targets.push_back(t);
      }
      std::vector<std::uint8_t> vis(n + 1, 7);
      visibleFrom(g, o, targets, vis.data());
      ASSERT_EQ(vis[n], 7) << "wrote past the batch";
      for (std::size_t i = 0; i < n; ++i) {
        ASSERT_EQ(vis[i], isVisible(g, o, targets[i]) ? 1 : 0)
            << "trial " << trial << " target " << i << " of " << n << " from " << o.transpose();
        blocked += vis[i] == 0;
        ++total;
      }
    }
  }
  EXPECT_GT(blocked, total / 10);
  EXPECT_LT(blocked, total * 9 / 10);
}

TEST(RayQuery, VisibleFromAtTheEndOfTheLabelsAndOnTinyGrids) {
  // Rays through and to the last voxels of the label array (the far corner row) read the right
  // byte, and grids of fewer than eight voxels answer too.
  std::mt19937 rng(91);
  for (const Vec3i& dims : {Vec3i(9, 3, 2), Vec3i(1, 2, 3), Vec3i(2, 2, 2), Vec3i(7, 1, 1), Vec3i(12, 4, 3)}) {
    OccupancyGrid g(Vec3d(0.1, -0.2, 0.0), dims, OccupancyGridConfig{});
    const auto n = static_cast<int>(g.numVoxels());
    for (int trial = 0; trial < 40; ++trial) {
      for (int i = 0; i < n; ++i) {
        const auto r = rng() % 10;
        g.set(g.fromLinear(static_cast<std::size_t>(i)), r < 5   ? VoxelState::kFree
                                                         : r < 8 ? VoxelState::kOccupied
                                                                 : VoxelState::kUnknown);
      }
      std::vector<VoxelIndex> targets;
      for (int i = std::max(0, n - 9); i < n; ++i) targets.push_back(g.fromLinear(static_cast<std::size_t>(i)));
      for (int k = 0; k < 8; ++k) targets.push_back(g.fromLinear(rng() % static_cast<std::size_t>(n)));
      // From the first voxels (rays along the array to its end) and from outside the grid.
      const Vec3d s = Vec3d::Constant(g.voxelSize());
      const std::vector<Vec3d> origins = {g.center(g.fromLinear(0)), g.origin_W() - s * 0.7,
                                          g.origin_W() + dims.cast<double>().cwiseProduct(s) + s * 0.3};
      for (const Vec3d& o : origins) {
        std::vector<std::uint8_t> vis(targets.size(), 7);
        visibleFrom(g, o, targets, vis.data());
        for (std::size_t i = 0; i < targets.size(); ++i)
          ASSERT_EQ(vis[i], isVisible(g, o, targets[i]) ? 1 : 0) << "dims " << dims.transpose() << " target " << i;
      }
    }
  }
}

TEST(RayQuery, HiddenBehindOccupiedLayerWallAndDoorway) {
  OccupancyGrid g(Vec3d(0.1, -0.2, 0.0), Vec3i(40, 30, 20), OccupancyGridConfig{});
  for (std::size_t i = 0; i < g.numVoxels(); ++i) g.set(g.fromLinear(i), VoxelState::kFree);
  for (int z = 0; z < 20; ++z)
    for (int y = 0; y < 30; ++y) g.set({20, y, z}, VoxelState::kOccupied);
  const Vec3d o = g.center({5, 14, 10});
  const Vec3d bmin = g.center({25, 10, 4}), bmax = g.center({30, 18, 15});
  EXPECT_TRUE(hiddenBehindOccupiedLayer(g, o, bmin, bmax));
  EXPECT_TRUE(hiddenBehindOccupiedLayer(g, g.center({34, 14, 10}), g.center({2, 2, 2}), g.center({8, 27, 17})));
  // The box reaching the wall, or the origin on the box's side: no layer strictly between.
  EXPECT_FALSE(hiddenBehindOccupiedLayer(g, o, g.center({20, 10, 4}), bmax));
  EXPECT_FALSE(hiddenBehindOccupiedLayer(g, g.center({22, 14, 10}), bmin, bmax));
  // An origin on the grid's outer layer of voxels: no claim.
  EXPECT_FALSE(hiddenBehindOccupiedLayer(g, g.center({0, 14, 10}), bmin, bmax));
  // A doorway where the segment to one box voxel crosses the wall: that voxel is visible, and the
  // box no longer hidden; a doorway outside every segment's crossing changes nothing.
  const VoxelIndex seen{27, 12, 6};
  const Vec3d c = g.center(seen);
  const double t = (g.corner({20, 0, 0}).x() + 0.5 * g.voxelSize() - o.x()) / (c.x() - o.x());
  const VoxelIndex hole = g.voxelAt(Vec3d(o + t * (c - o)));
  ASSERT_EQ(hole.x, 20);
  g.set(hole, VoxelState::kFree);
  EXPECT_TRUE(isVisible(g, o, seen));
  EXPECT_FALSE(hiddenBehindOccupiedLayer(g, o, bmin, bmax));
  g.set(hole, VoxelState::kOccupied);
  g.set({20, 1, 1}, VoxelState::kUnknown);  // unknown does not block, but it lies off the way here
  EXPECT_TRUE(hiddenBehindOccupiedLayer(g, o, bmin, bmax));
}

TEST(RayQuery, HiddenBehindOccupiedLayerOnlyWhereNothingIsVisible) {
  // Property over random walls (across any axis, with doorways and unknown patches) and random
  // origins (centres, corners, anywhere) and boxes: wherever the layer test says hidden, the walk
  // finds every voxel of the box blocked. Boxes hugging a doorway's edge test the margin.
  std::mt19937 rng(47);
  long claims = 0, cases = 0, hidden_by_walks = 0;
  for (int trial = 0; trial < 30; ++trial) {
    const Vec3i dims(24 + static_cast<int>(rng() % 20), 24 + static_cast<int>(rng() % 20), 16 + static_cast<int>(rng() % 10));
    OccupancyGrid g(Vec3d(-0.3, 0.2, -0.1), dims, OccupancyGridConfig{});
    for (std::size_t i = 0; i < g.numVoxels(); ++i) g.set(g.fromLinear(i), VoxelState::kFree);
    const int axis = static_cast<int>(rng() % 3);
    const int a = (axis + 1) % 3, b = (axis + 2) % 3;
    const int at = dims[axis] / 2 + static_cast<int>(rng() % 5) - 2;
    std::vector<std::array<int, 4>> doors;  // [a0, a1) × [b0, b1)
    for (int d = static_cast<int>(rng() % 3); d > 0; --d) {
      const int a0 = static_cast<int>(rng() % dims[a]), b0 = static_cast<int>(rng() % dims[b]);
      doors.push_back({a0, a0 + 1 + static_cast<int>(rng() % 6), b0, b0 + 1 + static_cast<int>(rng() % 6)});
    }
    for (int i = 0; i < dims[a]; ++i)
      for (int j = 0; j < dims[b]; ++j) {
        VoxelIndex v;
        int* vi[3] = {&v.x, &v.y, &v.z};
        *vi[axis] = at;
        *vi[a] = i;
        *vi[b] = j;
        bool open = false;
        for (const auto& d : doors) open |= i >= d[0] && i < d[1] && j >= d[2] && j < d[3];
        g.set(v, open ? (rng() % 2 ? VoxelState::kUnknown : VoxelState::kFree) : VoxelState::kOccupied);
      }
    const double s = g.voxelSize();
    std::uniform_real_distribution<double> U(0, 1);
    for (int k = 0; k < 300; ++k) {
      VoxelIndex ov{static_cast<int>(rng() % dims.x()), static_cast<int>(rng() % dims.y()), static_cast<int>(rng() % dims.z())};
      Vec3d o = k % 3 == 0 ? g.center(ov) : k % 3 == 1 ? g.corner(ov) : g.corner(ov) + Vec3d(U(rng), U(rng), U(rng)) * s;
      // The box on the other side of the wall (mostly), up to 8 voxels a side.
      VoxelIndex lo{static_cast<int>(rng() % dims.x()), static_cast<int>(rng() % dims.y()), static_cast<int>(rng() % dims.z())};
      int* li[3] = {&lo.x, &lo.y, &lo.z};
      const int oi = static_cast<int>(std::floor((o[axis] - g.origin_W()[axis]) / s));
      if (k % 4 != 0)
        *li[axis] = oi < at ? at + 1 + static_cast<int>(rng() % 4) : std::max(0, at - 5 - static_cast<int>(rng() % 4));
      VoxelIndex hi{lo.x + static_cast<int>(rng() % 8), lo.y + static_cast<int>(rng() % 8), lo.z + static_cast<int>(rng() % 8)};
      hi = {std::min(hi.x, dims.x() - 1), std::min(hi.y, dims.y() - 1), std::min(hi.z, dims.z() - 1)};
      if (!g.inBounds(lo)) continue;
      bool all_blocked = true;
      for (int z = lo.z; z <= hi.z; ++z)
        for (int y = lo.y; y <= hi.y; ++y)
          for (int x = lo.x; x <= hi.x; ++x) all_blocked &= !isVisible(g, o, {x, y, z});
      const bool claim = hiddenBehindOccupiedLayer(g, o, g.center(lo), g.center(hi));
      ++cases;
      claims += claim;
      hidden_by_walks += all_blocked;
      if (claim) {
        ASSERT_TRUE(all_blocked) << "trial " << trial << " case " << k << " from " << o.transpose();
      }
    }
  }
  EXPECT_GT(claims, cases / 5);
  EXPECT_GT(claims, hidden_by_walks / 2);  // and it is not trivially conservative
}
