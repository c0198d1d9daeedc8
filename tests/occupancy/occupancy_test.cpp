#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <random>

#include "occamview/core/error.h"
#include "occamview/occupancy/distance_field.h"
#include "occamview/occupancy/integrator.h"
#include "occamview/occupancy/ray_query.h"
#include "occamview/scene/primitives.h"
#include "occamview/sim/simulator.h"
#include "test_utils.h"

using namespace occamview;

namespace {

// Exact depth of the pixel ray in the box room [0,S]^3 (inner faces), no object.
double boxRayDepth(const Vec3d& o, const Vec3d& d, const Vec3d& S) {
  double t = 1e300;
  for (int a = 0; a < 3; ++a) {
    if (std::abs(d[a]) < 1e-15) continue;
    for (double plane : {0.0, S[a]}) {
      const double tt = (plane - o[a]) / d[a];
      if (tt > 0 && tt < t) t = tt;
    }
  }
  return t;
}

OccupancyGridConfig roomConfig() {
  OccupancyGridConfig c;
  c.margin_m = 0.2;
  return c;
}

}  // namespace

TEST(OccupancyGrid, IndexConventions) {
  Aabb b;
  b.min = Vec3f(-1, -1, 0);
  b.max = Vec3f(1, 0.5f, 1);
  OccupancyGrid g(b);
  EXPECT_EQ(g.dims(), Vec3i(40, 30, 20));
  EXPECT_TRUE(g.center({0, 0, 0}).isApprox(Vec3d(-0.975, -0.975, 0.025)));
  EXPECT_TRUE(g.corner({1, 0, 0}).isApprox(Vec3d(-0.95, -1, 0)));
  std::mt19937 rng(2);
  std::uniform_int_distribution<int> X(0, 39);
  for (int i = 0; i < 100; ++i) {
    const VoxelIndex v{X(rng), X(rng) % 30, X(rng) % 20};
    EXPECT_EQ(g.voxelAt(g.center(v)), v);
    EXPECT_EQ(g.fromLinear(g.linear(v)), v);
  }
  EXPECT_EQ(g.state({-1, 0, 0}), VoxelState::kUnknown);
  EXPECT_EQ(toTriState(VoxelState::kFreeNearSurface), TriState::kFree);
  OccupancyGridConfig bad;
  bad.voxel_size_m = 0;
  EXPECT_THROW(OccupancyGrid(b, bad), ConfigError);
}

TEST(ProjectiveUpdate, BoxRoomLabelsEqualTheAnalyticRule) {
  BoxRoomConfig rc;
  rc.with_object = false;
  const Scene scene = makeBoxRoom(rc);
  Simulator sim(scene);
  const PinholeCamera cam = sim.config().camera;
  OccupancyGrid grid(scene.bounds_W, roomConfig());
  const Vec3d S(4, 3, 2.5);
  const std::vector<Pose> poses = {lookAt(Vec3f(0.6f, 0.7f, 1.3f), Vec3f(1, 0.4f, -0.1f)),
                                   lookAt(Vec3f(3.2f, 2.1f, 1.7f), Vec3f(-1, -0.3f, -0.3f))};
  // The slow reference: label every voxel from the analytic depth of its nearest pixel's ray.
  std::vector<std::uint8_t> expect(grid.numVoxels(), 0);
  const auto& cfg = grid.config();
  for (const Pose& T : poses) {
    std::vector<std::size_t> occ_now;
    std::vector<std::size_t> free_now, shell_now;
    const Eigen::Matrix3d R = T.linear().cast<double>();
    const Vec3d t = T.translation().cast<double>();
    for (std::size_t i = 0; i < grid.numVoxels(); ++i) {
      if (expect[i] != 0) continue;
      const Vec3d p_C = R.transpose() * (grid.center(grid.fromLinear(i)) - t);
      if (p_C.z() <= 0) continue;
      const long u = std::lround(cam.fx * p_C.x() / p_C.z() + cam.cx);
      const long v = std::lround(cam.fy * p_C.y() / p_C.z() + cam.cy);
      if (u < 0 || v < 0 || u >= cam.width || v >= cam.height) continue;
      const Vec3d ray = R * Vec3d((u - cam.cx) / cam.fx, (v - cam.cy) / cam.fy, 1.0);
      const double d = boxRayDepth(t, ray, S);
      const double diff = d - p_C.z();
      if (std::abs(diff) < cfg.occupied_band_m)
        occ_now.push_back(i);
      else if (diff > cfg.surface_dist_m)
        free_now.push_back(i);
    }
    for (auto i : occ_now) expect[i] = 3;
    // Brute force: a free candidate is near-surface when some occupied voxel centre lies within
    // surface_dist; stamp that ball around every occupied voxel.
    std::vector<char> near(grid.numVoxels(), 0);
    const int r = static_cast<int>(std::ceil(cfg.surface_dist_m / grid.voxelSize()));
    for (std::size_t k = 0; k < expect.size(); ++k) {
      if (expect[k] != 3) continue;
      const VoxelIndex o = grid.fromLinear(k);
      for (int dz = -r; dz <= r; ++dz)
        for (int dy = -r; dy <= r; ++dy)
          for (int dx = -r; dx <= r; ++dx) {
            const VoxelIndex v{o.x + dx, o.y + dy, o.z + dz};
            if (!grid.inBounds(v)) continue;
            if ((grid.center(v) - grid.center(o)).norm() <= cfg.surface_dist_m + 1e-9) near[grid.linear(v)] = 1;
          }
    }
    for (auto i : free_now) expect[i] = near[i] ? 2 : 1;
    integrateProjective(grid, sim.render(T).depth, cam, T);
    std::size_t mismatch = 0;
    for (std::size_t i = 0; i < grid.numVoxels(); ++i) mismatch += grid.raw()[i] != expect[i];
    EXPECT_EQ(mismatch, 0u);
  }
  const VoxelCounts c = grid.counts();
  EXPECT_GT(c.occupied, 1000u);
  EXPECT_GT(c.free, 1000u);
  EXPECT_GT(c.free_near_surface, 1000u);
  // Nothing outside the room is ever observed: the margin behind every wall stays unknown.
  for (std::size_t i = 0; i < grid.numVoxels(); ++i) {
    const Vec3d p = grid.center(grid.fromLinear(i));
    const bool outside = (p.array() < -0.05).any() || (p.array() > S.array() + 0.05).any();
    if (outside) {
      ASSERT_EQ(grid.stateLinear(i), VoxelState::kUnknown) << p.transpose();
    }
  }
}

TEST(ProjectiveUpdate, VoxelBehindAnObjectStaysUnknownAndLabelsNeverChange) {
  const Scene scene = makeBoxRoom();  // cube at [2.5,3]x[1,1.5]x[0,0.5]
  Simulator sim(scene);
  OccupancyGrid grid(scene.bounds_W, roomConfig());
  const Pose T = lookAt(Vec3f(0.5f, 1.25f, 0.3f), Vec3f(1, 0, 0));
  integrateProjective(grid, sim.render(T).depth, sim.config().camera, T);
  // Between the cube's far face (x = 3) and the wall (x = 4), on the camera's line of sight.
  EXPECT_EQ(grid.state(grid.voxelAt(Vec3d(3.5, 1.25, 0.3))), VoxelState::kUnknown);
  EXPECT_EQ(grid.state(grid.voxelAt(Vec3d(2.51, 1.25, 0.3))), VoxelState::kOccupied);
  EXPECT_EQ(grid.state(grid.voxelAt(Vec3d(3.99, 0.3, 0.3))), VoxelState::kOccupied);  // wall beside it
  // More frames from random poses: a labelled voxel keeps its label.
  std::mt19937 rng(4);
  std::uniform_real_distribution<float> U(0.3f, 0.7f);
  for (int k = 0; k < 6; ++k) {
    const std::vector<std::uint8_t> before = grid.raw();
    const Pose Tk = poseFromTranslationQuaternion(Vec3f(U(rng) * 4, U(rng) * 3, U(rng) * 2.5f), Eigen::Quaternionf::UnitRandom());
    const IntegrationStats st = integrateProjective(grid, sim.render(Tk).depth, sim.config().camera, Tk);
    std::size_t changed = 0;
    for (std::size_t i = 0; i < before.size(); ++i) {
      if (before[i] != 0) {
        ASSERT_EQ(before[i], grid.raw()[i]);
      }
      changed += before[i] != grid.raw()[i];
    }
    EXPECT_EQ(changed, st.new_occupied + st.new_free + st.new_free_near_surface);
  }
}

TEST(ProjectiveUpdate, SameGridAtAnyThreadCountAndShellRules) {
  const Scene scene = makeBoxRoom();
  Simulator sim(scene);
  OccupancyGridConfig c1 = roomConfig(), c2 = roomConfig(), c3 = roomConfig();
  c1.num_threads = 1;
  c2.num_threads = 2;
  c3.shell = ShellRule::kResolve;
  OccupancyGrid g1(scene.bounds_W, c1), g2(scene.bounds_W, c2), g3(scene.bounds_W, c3);
  for (int k = 0; k < 4; ++k) {
    const Pose T = lookAt(Vec3f(1.0f + 0.5f * k, 0.8f, 1.2f), Vec3f(0.3f, 1, -0.2f * k));
    const Frame f = sim.render(T);
    integrateProjective(g1, f.depth, f.camera, T);
    integrateProjective(g2, f.depth, f.camera, T);
    integrateProjective(g3, f.depth, f.camera, T);
    if (k == 0) {
      // After one frame both rules label the same voxels occupied and free; kResolve adds the shell.
      for (std::size_t i = 0; i < g1.numVoxels(); ++i) {
        if (g1.stateLinear(i) != VoxelState::kUnknown) {
          ASSERT_EQ(g3.stateLinear(i), g1.stateLinear(i));
        }
      }
    }
  }
  EXPECT_EQ(g1.raw(), g2.raw());
  // Later frames: a shell voxel, once resolved, is never revised, even where another view would
  // have seen it occupied; so only count the shell voxels kResolve labels.
  std::size_t shell = 0;
  for (std::size_t i = 0; i < g1.numVoxels(); ++i) {
    if (g1.stateLinear(i) == VoxelState::kUnknown && g3.stateLinear(i) == VoxelState::kFreeNearSurface) ++shell;
  }
  EXPECT_GT(shell, 1000u);
  EXPECT_GT(g1.counts().unknown, g3.counts().unknown);
}

TEST(ProjectiveUpdate, InvalidDepthCreatesNoFreeSpace) {
  const Scene scene = makeBoxRoom();
  OccupancyGrid grid(scene.bounds_W, roomConfig());
  PinholeCamera cam;
  DepthImage zero(cam.width, cam.height, 1, 0.f);
  const IntegrationStats st = integrateProjective(grid, zero, cam, lookAt(Vec3f(2, 1.5f, 1), Vec3f(1, 0, 0)));
  EXPECT_EQ(st.new_free + st.new_occupied + st.new_free_near_surface, 0u);
  DepthImage wrong(10, 10, 1, 1.f);
  EXPECT_THROW(integrateProjective(grid, wrong, cam, Pose::Identity()), ConfigError);
}

TEST(RaycastUpdate, LabelsLieWhereTheGeometryIs) {
  BoxRoomConfig rc;
  rc.with_object = false;
  const Scene scene = makeBoxRoom(rc);
  Simulator sim(scene);
  OccupancyGridConfig cfg = roomConfig();
  cfg.integrator = IntegratorType::kRaycast;
  OccupancyGrid grid(scene.bounds_W, cfg);
  const Pose T = lookAt(Vec3f(1.0f, 1.0f, 1.2f), Vec3f(1, 0.5f, -0.2f));
  const Frame f = sim.render(T);
  integrateDepth(grid, f.depth, f.camera, T);
  const VoxelCounts c = grid.counts();
  EXPECT_GT(c.occupied, 500u);
  EXPECT_GT(c.free + c.free_near_surface, 1000u);
  const double s = grid.voxelSize();
  for (std::size_t i = 0; i < grid.numVoxels(); ++i) {
    const Vec3d p = grid.center(grid.fromLinear(i));
    const double to_face = std::min({p.x(), p.y(), p.z(), 4 - p.x(), 3 - p.y(), 2.5 - p.z()});
    // Occupied: the ray's end voxel, or a voxel on the way within the band of the pixel's depth.
    if (grid.stateLinear(i) == VoxelState::kOccupied) {
      ASSERT_LT(std::abs(to_face), cfg.occupied_band_m + s * std::sqrt(3.0) / 2) << p.transpose();
    }
    if (grid.stateLinear(i) == VoxelState::kFree) {
      ASSERT_GT(to_face, 0.0) << p.transpose();
    }
  }
}

TEST(OccupiedDistance, SitePropagationMatchesBruteForce) {
  const Scene scene = makeBoxRoom();
  Simulator sim(scene);
  OccupancyGrid grid(scene.bounds_W, roomConfig());
  for (const Pose& T :
       {lookAt(Vec3f(0.5f, 0.5f, 1.5f), Vec3f(1, 0.6f, -0.4f)), lookAt(Vec3f(3.5f, 2.5f, 1.0f), Vec3f(-1, -0.7f, -0.2f))}) {
    const Frame f = sim.render(T);
    integrateProjective(grid, f.depth, f.camera, T);
  }
  std::vector<std::size_t> occ;
  for (std::size_t i = 0; i < grid.numVoxels(); ++i) {
    if (grid.stateLinear(i) == VoxelState::kOccupied) occ.push_back(i);
  }
  std::mt19937 rng(8);
  std::uniform_int_distribution<std::size_t> pick(0, grid.numVoxels() - 1);
  int mismatches = 0;
  for (int k = 0; k < 3000; ++k) {
    const std::size_t i = pick(rng);
    const VoxelIndex v = grid.fromLinear(i);
    int best = 1 << 30;
    for (auto o : occ) {
      const VoxelIndex w = grid.fromLinear(o);
      best = std::min(best, (v.x - w.x) * (v.x - w.x) + (v.y - w.y) * (v.y - w.y) + (v.z - w.z) * (v.z - w.z));
    }
    const int cap = grid.occupiedDistSqCap();
    mismatches += std::min(best, cap) != std::min<int>(grid.occupiedDistSq(i), cap);
  }
  EXPECT_EQ(mismatches, 0);
}

TEST(DistanceTransform, ExactAgainstBruteForce) {
  std::mt19937 rng(6);
  const Vec3i dims(13, 9, 7);
  std::vector<std::uint8_t> obs(13 * 9 * 7, 0);
  for (auto& o : obs) o = (rng() % 23) == 0;
  const auto sq = squaredDistanceTransform(obs, dims);
  for (std::size_t i = 0; i < obs.size(); ++i) {
    const int x = static_cast<int>(i % 13), y = static_cast<int>((i / 13) % 9), z = static_cast<int>(i / 117);
    float best = 1e20f;
    for (std::size_t k = 0; k < obs.size(); ++k) {
      if (!obs[k]) continue;
      const int a = static_cast<int>(k % 13) - x, b = static_cast<int>((k / 13) % 9) - y, c = static_cast<int>(k / 117) - z;
      best = std::min(best, static_cast<float>(a * a + b * b + c * c));
    }
    ASSERT_FLOAT_EQ(sq[i], best) << i;
  }
}

TEST(OccupancyGrid, RevisionStampFollowsEveryChange) {
  OccupancyGrid a(Aabb{Vec3f::Zero(), Vec3f(1.f, 1.f, 1.f)}, OccupancyGridConfig{});
  OccupancyGrid b(Aabb{Vec3f::Zero(), Vec3f(1.f, 1.f, 1.f)}, OccupancyGridConfig{});
  const std::uint64_t r0 = a.revision();
  EXPECT_EQ(a.revision(), r0) << "no change, same stamp";
  EXPECT_NE(b.revision(), r0) << "two grids never share a stamp by chance";
  a.set({1, 2, 3}, VoxelState::kFree);
  const std::uint64_t r1 = a.revision();
  EXPECT_NE(r1, r0);
  a.set({1, 2, 3}, VoxelState::kFree);  // the same label again still counts as a change
  EXPECT_NE(a.revision(), r1);
  const std::uint64_t r2 = a.revision();
  a.markOccupied({a.linear({4, 4, 4})});
  EXPECT_NE(a.revision(), r2);
  b.copyFrom(a);
  EXPECT_EQ(b.revision(), a.revision()) << "a copy has the same contents";
  b.set({0, 0, 0}, VoxelState::kFree);
  EXPECT_NE(b.revision(), a.revision());
  const std::uint64_t ra = a.revision();
  OccupancyGrid c(std::move(a));
  EXPECT_EQ(c.revision(), ra);
  EXPECT_NE(a.revision(), ra) << "the moved-from grid is another (empty) one";  // NOLINT(bugprone-use-after-move)
  test::TempDir tmp;
  c.save(tmp.str("g.bin"));
  EXPECT_NE(OccupancyGrid::load(tmp.str("g.bin")).revision(), c.revision()) << "a loaded grid is a new one";
}

TEST(OccupancyGrid, SaveLoadRoundTripAndBadFiles) {
  test::TempDir tmp;
  const Scene scene = makeBoxRoom();
  Simulator sim(scene);
  OccupancyGridConfig cfg = roomConfig();
  cfg.surface_dist_m = 0.3;
  cfg.shell = ShellRule::kResolve;
  OccupancyGrid g(scene.bounds_W, cfg);
  const Pose T = lookAt(Vec3f(1, 1, 1.2f), Vec3f(1, 0.4f, -0.2f));
  integrateProjective(g, sim.render(T).depth, sim.config().camera, T);
  g.save(tmp.str("g.bin"));
  const OccupancyGrid r = OccupancyGrid::load(tmp.str("g.bin"));
  EXPECT_EQ(r.raw(), g.raw());
  EXPECT_EQ(r.dims(), g.dims());
  EXPECT_TRUE(r.origin_W().isApprox(g.origin_W()));
  EXPECT_EQ(r.config().shell, ShellRule::kResolve);
  EXPECT_DOUBLE_EQ(r.config().surface_dist_m, 0.3);
  for (std::size_t i = 0; i < g.numVoxels(); i += 7) ASSERT_EQ(r.occupiedDistSq(i), g.occupiedDistSq(i));
  EXPECT_THROW(OccupancyGrid::load(tmp.str("none.bin")), IoError);
  std::ofstream(tmp.str("bad.bin")) << "garbage";
  EXPECT_THROW(OccupancyGrid::load(tmp.str("bad.bin")), FormatError);
  {
    std::ifstream f(tmp.str("g.bin"), std::ios::binary);
    std::string all((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
    std::ofstream(tmp.str("t.bin"), std::ios::binary) << all.substr(0, all.size() - 5);
  }
  EXPECT_THROW(OccupancyGrid::load(tmp.str("t.bin")), FormatError);
  const ImageRgb8 img = g.sliceImage(1.0, 2);
  EXPECT_EQ(img.width(), g.dims().x() * 2);
  EXPECT_THROW(g.sliceImage(100.0), ConfigError);
  EXPECT_EQ(g.topDownImage(1).height(), g.dims().y());
}
