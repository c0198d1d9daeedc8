// The OccamView selector: each factor of eq. 9 on hand-built grids, the fast AC against the brute
// force, the geo-floor guarantee (eq. 14) and the three fallbacks (eq. 15).

#include "occamview/selection/occamview_selector.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "selection/random_scenes.h"

namespace occamview {
namespace {

// 4 m cube of free space, 5 cm voxels.
OccupancyGrid freeGrid() {
  OccupancyGrid g(Aabb{Vec3f::Zero(), Vec3f(4.f, 4.f, 4.f)}, OccupancyGridConfig{});
  for (int z = 0; z < g.dims().z(); ++z)
    for (int y = 0; y < g.dims().y(); ++y)
      for (int x = 0; x < g.dims().x(); ++x) g.set({x, y, z}, VoxelState::kFree);
  return g;
}

// One object at x with one proxy voxel at v (set UNK in the grid).
ObjectProxy oneVoxel(OccupancyGrid& g, const Vec3d& centroid, const VoxelIndex& v, double w = 1.0) {
  g.set(v, VoxelState::kUnknown);
  ObjectProxy p;
  p.weight = w;
  p.voxels = {v};
  p.centers_W = {g.center(v)};
  p.normals_W = {(g.center(v) - centroid).normalized()};
  return p;
}

using test::looking;
using test::randomCandidates;

TEST(ProxyCoverage, EachFactorOfEquationNine) {
  OccupancyGrid g = freeGrid();
  const PinholeCamera cam;
  OccamViewConfig cfg;
  cfg.tau_conf = 0;
  // Object centroid at (2, 2, 2); its proxy voxel on the +x side.
  const VoxelIndex v = g.voxelAt(Vec3d(2.3, 2.0, 2.0));
  const Vec3d x(2.0, 2.0, 2.0);
  const std::vector<ObjectProxy> prox = {oneVoxel(g, x, v, 0.8)};
  const Vec3f vc = g.center(v).cast<float>();
  std::vector<Candidate> c = {
      looking(Vec3f(3.5f, 2.0f, 2.0f), vc),                       // 0: outward side, facing it: credit
      looking(Vec3f(0.5f, 2.0f, 2.0f), vc),                       // 1: inward side (behind the centroid): none
      looking(Vec3f(3.5f, 2.0f, 2.0f), Vec3f(3.5f, 3.5f, 2.0f)),  // 2: outward but looking away: none
      looking(Vec3f(2.45f, 2.0f, 2.0f), vc),                      // 3: closer than near (0.2 m)? |0.15|: none
  };
  auto ac = proxyCoverageReference(prox, g, cam, c, cfg);
  EXPECT_DOUBLE_EQ(ac[0], 0.8);
  EXPECT_DOUBLE_EQ(ac[1], 0.0);
  EXPECT_DOUBLE_EQ(ac[2], 0.0);
  EXPECT_DOUBLE_EQ(ac[3], 0.0);
  // UNK between camera and voxel does not block.
  for (int x2 = g.voxelAt(Vec3d(2.6, 2, 2)).x; x2 < g.voxelAt(Vec3d(3.2, 2, 2)).x; ++x2)
    g.set({x2, v.y, v.z}, VoxelState::kUnknown);
  EXPECT_DOUBLE_EQ(proxyCoverageReference(prox, g, cam, c, cfg)[0], 0.8);
  // An OCC wall between them does.
  g.set({g.voxelAt(Vec3d(3.0, 2, 2)).x, v.y, v.z}, VoxelState::kOccupied);
  EXPECT_DOUBLE_EQ(proxyCoverageReference(prox, g, cam, c, cfg)[0], 0.0);
  // … unless occlusion is switched off (ablation); the outward test likewise.
  OccamViewConfig no_occ = cfg;
  no_occ.occlusion = false;
  EXPECT_DOUBLE_EQ(proxyCoverageReference(prox, g, cam, c, no_occ)[0], 0.8);
  OccamViewConfig no_out = no_occ;
  no_out.outward = false;
  EXPECT_DOUBLE_EQ(proxyCoverageReference(prox, g, cam, c, no_out)[1], 0.8);
  // Objects under τ_conf count for nothing.
  OccamViewConfig strict = no_occ;
  strict.tau_conf = 0.9;
  EXPECT_DOUBLE_EQ(proxyCoverageReference(prox, g, cam, c, strict)[0], 0.0);
}

TEST(ProxyCoverage, FastEqualsBruteForceOnRandomScenes) {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(0.2, 1.8);
  int hidden = 0;  // candidates whose bound lost a proxy to hiddenBehindOccupiedLayer
  for (int trial = 0; trial < 10; ++trial) {
    OccupancyGrid g(Aabb{Vec3f::Zero(), Vec3f(2.f, 2.f, 2.f)}, OccupancyGridConfig{});
    for (int z = 0; z < g.dims().z(); ++z)
      for (int y = 0; y < g.dims().y(); ++y)
        for (int x = 0; x < g.dims().x(); ++x) {
          const auto r = rng() % 1000;
          g.set({x, y, z}, r < 700 ? VoxelState::kFree : r < 995 ? VoxelState::kUnknown : VoxelState::kOccupied);
        }
    // From trial 5 on, a wall across x (every other one with a doorway): proxies behind it are
    // skipped whole from the far side, and the walks must still count what the doorway shows.
    const bool wall = trial >= 5;
    if (wall) {
      const int wx = g.dims().x() / 2, h0 = static_cast<int>(rng() % 10) + 5;
      for (int z = 0; z < g.dims().z(); ++z)
        for (int y = 0; y < g.dims().y(); ++y) {
          const bool door = trial % 2 == 0 && y >= h0 && y < h0 + 8 && z < 30;
          g.set({wx, y, z}, door ? VoxelState::kFree : VoxelState::kOccupied);
        }
    }
    std::vector<ObjectProxy> prox;  // hand-made: random voxels around random centroids
    for (int j = 0; j < 3; ++j) {
      ObjectProxy p;
      p.object = j;
      p.weight = 0.2 + 0.3 * j;
      const Vec3d x(u(rng), u(rng), u(rng));
      for (int k = 0; k < 60; ++k) {
        const VoxelIndex v = g.voxelAt(Vec3d(x + Vec3d(u(rng) - 1, u(rng) - 1, u(rng) - 1) * 0.5));
        if (!g.inBounds(v) || g.tri(v) != TriState::kUnk) continue;
        if (wall && (v.x >= g.dims().x() / 2) != (x.x() >= 1.0)) continue;  // on the centroid's side
        p.voxels.push_back(v);
        p.centers_W.push_back(g.center(v));
        p.normals_W.push_back((g.center(v) - x).normalized());
      }
      prox.push_back(p);
    }
    std::vector<Candidate> c;
    for (int i = 0; i < 6; ++i) {
      const Vec3f o(static_cast<float>(u(rng)), static_cast<float>(u(rng)), static_cast<float>(u(rng)));
      for (int k = 0; k < 5; ++k) {
        const Vec3f d(static_cast<float>(u(rng) - 1), static_cast<float>(u(rng) - 1), static_cast<float>(u(rng) - 1));
        c.push_back(Candidate{lookAt(o, d.normalized()), 1.0});
      }
    }
    OccamViewConfig cfg;
    const PinholeCamera cam;
    const auto ref = proxyCoverageReference(prox, g, cam, c, cfg);
    EXPECT_EQ(proxyCoverage(prox, g, cam, c, cfg, 1), ref);
    EXPECT_EQ(proxyCoverage(prox, g, cam, c, cfg, 2), ref);
    EXPECT_TRUE(std::any_of(ref.begin(), ref.end(), [](double v) { return v > 0; })) << trial;
    // The bound the pruning starts from: never below the exact AC, and without a wall equal to
    // it without the occluders (the grown frustum adds nothing here: no voxel centre lies within
    // 1e-4 of a plane); with one, below that where a proxy is hidden behind it.
    const auto bound = proxyCoverageBound(prox, g, cam, c, cfg, 2);
    OccamViewConfig no_occ = cfg;
    no_occ.occlusion = false;
    const auto unoccluded = proxyCoverageReference(prox, g, cam, c, no_occ);
    for (std::size_t i = 0; i < c.size(); ++i) {
      EXPECT_GE(bound[i], ref[i]) << trial << " " << i;
      if (wall) {
        EXPECT_LE(bound[i], unoccluded[i]) << trial << " " << i;
        hidden += bound[i] < unoccluded[i];
      } else {
        EXPECT_EQ(bound[i], unoccluded[i]) << trial << " " << i;
      }
    }
  }
  EXPECT_GT(hidden, 0) << "no proxy was ever hidden behind the wall";
}

TEST(Normalise, MaxAndMinMax) {
  EXPECT_EQ(normaliseScores({1, 2, 4}, ScoreNormalisation::kMax), (std::vector<double>{0.25, 0.5, 1.0}));
  EXPECT_EQ(normaliseScores({1, 2, 5}, ScoreNormalisation::kMinMax), (std::vector<double>{0.0, 0.25, 1.0}));
  EXPECT_EQ(normaliseScores({0, 0}, ScoreNormalisation::kMax), (std::vector<double>{0.0, 0.0}));
}

TEST(FloorChoice, WinnerOnBracketsWinsForEveryAcInThemAndEveryM) {
  // floorWinner with each AC only bracketed: whenever it names a winner, sampled ACs inside the
  // brackets and sampled M inside [m_lo, m_hi] give that winner (first index on ties); with
  // lo = hi it agrees with floorChoiceIsDecided.
  // Hand case at M = 2, λ = 1: candidate 1 can reach 0.8 + hi/2; it cannot catch 0.9 with hi = 0.1
  // but can with hi = 1.
  EXPECT_EQ(floorWinner({0, 1}, {0.9, 0.8}, {0.0, 0.0}, {0.0, 0.1}, 1.0, 2.0, 2.0), std::size_t{0});
  EXPECT_EQ(floorWinner({0, 1}, {0.9, 0.8}, {0.0, 0.0}, {0.0, 1.0}, 1.0, 2.0, 2.0), std::numeric_limits<std::size_t>::max());
  std::mt19937 rng(9);
  std::uniform_real_distribution<double> u(0, 1);
  int decided = 0, undecided = 0;
  for (int trial = 0; trial < 3000; ++trial) {
    const std::size_t n = 1 + rng() % 4;
    std::vector<std::size_t> fl;
    std::vector<double> g(8), lo(8), hi(8);
    for (std::size_t k = 0; k < n; ++k) fl.push_back(k * 2 + rng() % 2);
    for (std::size_t i = 0; i < 8; ++i) {
      g[i] = 0.85 + 0.15 * u(rng);
      lo[i] = 10 * u(rng);
      hi[i] = lo[i] + (trial % 3 == 0 ? 0.0 : 10 * u(rng) * u(rng));
    }
    const double m_lo = 0.5 + 10 * u(rng), m_hi = m_lo * (1 + 2 * u(rng) * (trial % 2));
    const double lambda = 0.2 + u(rng);
    const std::size_t w = floorWinner(fl, g, lo, hi, lambda, m_lo, m_hi);
    if (trial % 3 == 0) {
      EXPECT_EQ(w != std::numeric_limits<std::size_t>::max(), floorChoiceIsDecided(fl, g, lo, lambda, m_lo, m_hi));
    }
    if (w == std::numeric_limits<std::size_t>::max()) {
      ++undecided;
      continue;
    }
    ++decided;
    for (int j = 0; j < 200; ++j) {
      const double m = m_lo + (m_hi - m_lo) * u(rng);
      std::vector<double> a(8);
      for (std::size_t i = 0; i < 8; ++i) a[i] = j % 4 == 0 ? (u(rng) < 0.5 ? lo[i] : hi[i]) : lo[i] + (hi[i] - lo[i]) * u(rng);
      std::size_t best = fl[0];
      for (std::size_t k = 1; k < fl.size(); ++k)
        if (g[fl[k]] + lambda * a[fl[k]] / m > g[best] + lambda * a[best] / m) best = fl[k];
      ASSERT_EQ(best, w) << "trial " << trial << " M " << m;
    }
  }
  EXPECT_GT(decided, 300);
  EXPECT_GT(undecided, 300);
}

struct SelectFixture : ::testing::Test {
  OccupancyGrid g = freeGrid();
  PinholeCamera cam;
};

// The stopping rule of the pruning: when it says the floor choice is decided over [m_lo, m_hi], the
// argmax of eq. 13 is the same at every M inside (checked densely); a choice that flips inside the
// bracket is never called decided.
TEST(FloorChoice, DecidedMeansTheSameArgmaxOverTheWholeBracket) {
  // Hand case: at M = 1 candidate 0 wins (0.5 + 1.0 > 0.9 + 0.1), at M = 4 candidate 1 wins
  // (0.9 + 0.025 > 0.5 + 0.25): decided at either end alone, not over [1, 4].
  const std::vector<std::size_t> floor = {0, 1};
  const std::vector<double> geo = {0.5, 0.9}, ac = {1.0, 0.1};
  EXPECT_TRUE(floorChoiceIsDecided(floor, geo, ac, 1.0, 1.0, 1.0));
  EXPECT_TRUE(floorChoiceIsDecided(floor, geo, ac, 1.0, 4.0, 4.0));
  EXPECT_FALSE(floorChoiceIsDecided(floor, geo, ac, 1.0, 1.0, 4.0));
  EXPECT_FALSE(floorChoiceIsDecided(floor, {0.5, 0.5}, {1.0, 1.0}, 1.0, 1.0, 2.0)) << "a tie is not decided";
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(0, 1);
  int decided = 0, undecided = 0;
  for (int trial = 0; trial < 2000; ++trial) {
    const std::size_t n = 1 + rng() % 4;
    std::vector<std::size_t> fl;
    std::vector<double> g(8, 0), a(8, 0);
    for (std::size_t k = 0; k < n; ++k) fl.push_back(k * 2);
    for (std::size_t i = 0; i < 8; ++i) {
      g[i] = u(rng);
      a[i] = 10 * u(rng);
    }
    const double lo = 0.5 + 10 * u(rng), hi = lo * (1 + 3 * u(rng));
    const double lambda = 0.2 + u(rng);
    if (!floorChoiceIsDecided(fl, g, a, lambda, lo, hi)) {
      ++undecided;
      continue;
    }
    ++decided;
    std::size_t first = fl.size();
    for (int j = 0; j <= 200; ++j) {
      const double m = lo + (hi - lo) * j / 200.0;
      std::size_t w = 0;
      for (std::size_t k = 1; k < fl.size(); ++k)
        if (g[fl[k]] + lambda * a[fl[k]] / m > g[fl[w]] + lambda * a[fl[w]] / m) w = k;
      if (first == fl.size()) first = w;
      ASSERT_EQ(w, first) << "trial " << trial << " M " << m;
    }
  }
  EXPECT_GT(decided, 100);
  EXPECT_GT(undecided, 100);
}

TEST_F(SelectFixture, FallbacksReturnTheGeometricChoice) {
  std::vector<Candidate> c = {looking({1, 1, 2}, {2, 2, 2}, 0.3), looking({3, 3, 2}, {2, 2, 2}, 0.5),
                              looking({3, 1, 2}, {2, 2, 2}, 0.5)};
  OccamViewSelector sel;
  // 1: no memory.
  Selection s = sel.select(SelectionContext{g, cam, nullptr, Pose::Identity(), 0}, c);
  EXPECT_EQ(s.index, 1u);
  EXPECT_EQ(s.reason, SelectionReason::kFallback);
  EXPECT_EQ(s.note, "memory_empty");
  // 2: an object but no UNK voxel around it.
  ObjectMemory mem;
  Frame f;
  f.camera = cam;
  f.depth = DepthImage(cam.width, cam.height, 1, 2.0f);
  f.instance = InstanceImage(cam.width, cam.height, 1, -1);
  f.T_W_C = lookAt(Vec3f(0.2f, 2.f, 2.f), Vec3f(1, 0, 0));
  mem.update({Detection{130, 70, 170, 100, "chair", 0.9f}}, f);
  ASSERT_EQ(mem.objects().size(), 1u);
  s = sel.select(SelectionContext{g, cam, &mem, Pose::Identity(), 0}, c);
  EXPECT_EQ(s.note, "no_proxy_voxels");
  EXPECT_EQ(s.index, 1u);
  // 3: proxy voxels that no candidate sees (all behind OCC).
  const Vec3d x = mem.objects()[0].centroid_W;
  g.set(g.voxelAt(Vec3d(x + Vec3d(0, 0, 0.2))), VoxelState::kUnknown);
  for (int i = 0; i < g.dims().x(); ++i)
    for (int j = 0; j < g.dims().y(); ++j) g.set({i, j, g.voxelAt(Vec3d(0, 0, x.z() + 0.3)).z}, VoxelState::kOccupied);
  for (int i = 0; i < g.dims().x(); ++i)
    for (int j = 0; j < g.dims().y(); ++j) g.set({i, j, g.voxelAt(Vec3d(0, 0, x.z() + 0.1)).z}, VoxelState::kOccupied);
  s = sel.select(SelectionContext{g, cam, &mem, Pose::Identity(), 0}, c);
  EXPECT_EQ(s.note, "zero_coverage");
  EXPECT_EQ(s.index, 1u);
}

TEST_F(SelectFixture, FloorGuaranteeAndLambdaZeroIsGeometric) {
  // Random memories, grids and candidates through the real selector: the choice always satisfies
  // eq. 14, and with λ = 0 it is the geometric argmax.
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(0, 1);
  OccupancyGrid grid(Aabb{Vec3f::Zero(), Vec3f(2.f, 2.f, 2.f)}, OccupancyGridConfig{});
  int object_choices = 0;
  long pruned = 0;
  int bracketed = 0;  // choices decided without the exact maximum
  for (int trial = 0; trial < 60; ++trial) {
    test::randomLabels(grid, rng, 0.5, 0.99);
    std::vector<ObjectEntry> objs(1 + rng() % 3);
    for (auto& o : objs) {
      o = test::randomBox(rng);
      o.weight = 0.5 + 0.5 * u(rng);
    }
    ObjectMemory mem;
    mem.setObjects(objs);
    const int n = 2 + static_cast<int>(rng() % 12);
    const std::vector<Candidate> c = randomCandidates(rng, n, 8);
    OccamViewConfig cfg;
    cfg.tau = u(rng);
    cfg.lambda = trial % 3 == 0 ? 0.0 : 5 * u(rng);
    cfg.normalisation = trial % 2 ? ScoreNormalisation::kMax : ScoreNormalisation::kMinMax;
    OccamViewSelector sel(cfg);
    const Selection s = sel.select(SelectionContext{grid, cam, &mem, Pose::Identity(), 0}, c);
    // Pruning (the default) changes nothing but the work: the same choice, reason, floor and
    // scores as scoring every candidate, and the same AC wherever it computed one; only when the
    // choice was decided on brackets are the winner's ac, ac_hat and s (and the geometric
    // choice's ac) possibly unknown (NaN).
    OccamViewConfig full_cfg = cfg;
    full_cfg.prune = false;
    OccamViewSelector full(full_cfg);
    const Selection f = full.select(SelectionContext{grid, cam, &mem, Pose::Identity(), 0}, c);
    const SelectionDiagnostics& sd = sel.diagnostics();
    const SelectionDiagnostics& fd = full.diagnostics();
    EXPECT_EQ(s.index, f.index) << trial;
    EXPECT_EQ(s.reason, f.reason) << trial;
    EXPECT_EQ(sd.floor_set, fd.floor_set) << trial;
    for (const auto& [name, value] : f.scores) {
      const auto it = std::find_if(s.scores.begin(), s.scores.end(), [&](const auto& kv) { return kv.first == name; });
      ASSERT_NE(it, s.scores.end()) << name;
      // Decided on brackets: the winner's AC (and the geometric choice's) may be unknown, and its
      // normalised values are unknown unless its AC and the maximum are exact.
      const bool unknown = (name == "ac_hat" || name == "s" || name == "ac" || name == "geo_choice_ac") && std::isnan(it->second);
      if (name != "ac_positions" && !unknown) {
        EXPECT_EQ(it->second, value) << trial << " " << name;
      }
    }
    const auto upper = std::find_if(s.scores.begin(), s.scores.end(), [](const auto& kv) { return kv.first == "ac_max_upper"; });
    if (upper != s.scores.end()) {
      ++bracketed;
      double exact_max = 0;
      for (double v : fd.candidate_ac) exact_max = std::max(exact_max, v);
      double walked_max = 0;
      for (double v : sd.candidate_ac) walked_max = std::isnan(v) ? walked_max : std::max(walked_max, v);
      EXPECT_LT(walked_max, exact_max + 1e-12) << trial;
      EXPECT_GE(upper->second, exact_max) << trial;  // the bracket holds the true maximum
    }
    ASSERT_EQ(sd.candidate_ac.size(), fd.candidate_ac.size());
    for (std::size_t i = 0; i < c.size(); ++i) {
      if (!std::isnan(sd.candidate_ac[i])) {
        EXPECT_EQ(sd.candidate_ac[i], fd.candidate_ac[i]) << trial << " " << i;
      }
      EXPECT_FALSE(std::isnan(fd.candidate_ac[i]));
    }
    pruned += std::count_if(sd.candidate_ac.begin(), sd.candidate_ac.end(), [](double v) { return std::isnan(v); });
    std::vector<double> geo;
    for (const auto& cc : c) geo.push_back(cc.geo_gain);
    const auto gh = normaliseScores(geo, cfg.normalisation);
    const double gstar = *std::max_element(gh.begin(), gh.end());
    EXPECT_GE(gh[s.index], cfg.tau * gstar) << trial;  // eq. 14
    if (cfg.lambda == 0) {
      EXPECT_EQ(s.index, argmaxGeoGain(c)) << trial;
    }
    object_choices += s.reason == SelectionReason::kObjectCoverage;
    if (s.reason != SelectionReason::kFallback) {
      for (std::size_t i : sd.floor_set) EXPECT_GE(gh[i], cfg.tau * gstar);
      EXPECT_EQ(std::count(sd.floor_set.begin(), sd.floor_set.end(), s.index), 1);
    }
  }
  EXPECT_GT(object_choices, 0) << "the test never exercised a re-ranked choice";
  EXPECT_GT(pruned, 0) << "the test never exercised the pruning";
  EXPECT_GT(bracketed, 0) << "the test never decided a choice without the exact maximum";
}

TEST_F(SelectFixture, OneSelectorAcrossStepsEqualsAFreshOneEachStep) {
  // Planning steps through one selector (proxies, their arrays and nothing else carried over):
  // voxels become known, objects move or gain weight, the candidates change. Each step's
  // selection equals that of a selector that never saw the steps before.
  std::mt19937_64 rng(23);
  std::uniform_real_distribution<double> u(0, 1);
  OccupancyGrid grid(Aabb{Vec3f::Zero(), Vec3f(2.f, 2.f, 2.f)}, OccupancyGridConfig{});
  test::randomLabels(grid, rng, 0.4, 0.98);
  std::vector<ObjectEntry> objs(3);
  for (auto& o : objs) {
    o = test::randomBox(rng, 0.1, 0.15);
    o.weight = 0.6 + 0.3 * u(rng);
  }
  OccamViewConfig cfg;
  cfg.lambda = 2.0;
  cfg.tau = 0.5;
  OccamViewSelector carried(cfg);
  int kept_steps = 0;
  for (int step = 0; step < 12; ++step) {
    if (step % 3 != 1) {  // observations (none at some steps: every proxy stays as it was)
      for (int k = 0; k < 400; ++k) {
        const VoxelIndex v = grid.fromLinear(rng() % grid.numVoxels());
        if (grid.state(v) == VoxelState::kUnknown) grid.set(v, u(rng) < 0.8 ? VoxelState::kFree : VoxelState::kOccupied);
      }
    } else {
      ++kept_steps;
    }
    if (step % 4 == 3) objs[rng() % objs.size()].centroid_W.x() += 0.05;
    if (step % 5 == 2) objs[rng() % objs.size()].weight += 0.02;
    ObjectMemory mem;
    mem.setObjects(objs);
    const std::vector<Candidate> c = randomCandidates(rng, 8, 4);
    const SelectionContext ctx{grid, cam, &mem, Pose::Identity(), 10 * step};
    const Selection a = carried.select(ctx, c);
    OccamViewSelector fresh(cfg);
    const Selection b = fresh.select(ctx, c);
    const SelectionDiagnostics& ad = carried.diagnostics();
    const SelectionDiagnostics& bd = fresh.diagnostics();
    EXPECT_EQ(a.index, b.index) << step;
    EXPECT_EQ(a.reason, b.reason) << step;
    EXPECT_EQ(ad.floor_set, bd.floor_set) << step;
    ASSERT_EQ(ad.candidate_ac.size(), bd.candidate_ac.size());
    for (std::size_t i = 0; i < c.size(); ++i) {
      if (std::isnan(bd.candidate_ac[i])) {
        EXPECT_TRUE(std::isnan(ad.candidate_ac[i])) << step << " " << i;
      } else {
        EXPECT_EQ(ad.candidate_ac[i], bd.candidate_ac[i]) << step << " " << i;
      }
    }
    ASSERT_EQ(a.scores.size(), b.scores.size()) << step;
    for (std::size_t k = 0; k < a.scores.size(); ++k) {
      EXPECT_EQ(a.scores[k].first, b.scores[k].first) << step;
      if (!(std::isnan(a.scores[k].second) && std::isnan(b.scores[k].second))) {
        EXPECT_EQ(a.scores[k].second, b.scores[k].second) << step << " " << a.scores[k].first;
      }
    }
  }
  EXPECT_GT(kept_steps, 2);
}

TEST_F(SelectFixture, ChosenCreditSplitsTheChosenViewsAcByObject) {
  // Random grids and objects: the chosen view's credit per object is the brute-force AC of that
  // object's proxy alone, and the parts add up to the chosen view's AC.
  std::mt19937_64 rng(31);
  std::uniform_real_distribution<double> u(0, 1);
  int credited_steps = 0, multi = 0;
  for (int trial = 0; trial < 12; ++trial) {
    OccupancyGrid grid(Aabb{Vec3f::Zero(), Vec3f(2.f, 2.f, 2.f)}, OccupancyGridConfig{});
    test::randomLabels(grid, rng, 0.4, 0.98);
    std::vector<ObjectEntry> objs(4);
    for (auto& o : objs) {
      o = test::randomBox(rng, 0.1, 0.15);
      o.weight = 0.2 + 0.7 * u(rng);  // some under τ_conf: they hold no credit
    }
    ObjectMemory mem;
    mem.setObjects(objs);
    OccamViewConfig cfg;
    cfg.lambda = 2.0;
    cfg.tau = 0.5;
    cfg.prune = trial % 2 == 0;
    OccamViewSelector sel(cfg);
    const std::vector<Candidate> c = randomCandidates(rng, 8, 4);
    const Selection s = sel.select(SelectionContext{grid, cam, &mem, Pose::Identity(), 0}, c);
    const auto& credit = sel.diagnostics().chosen_credit;
    const auto prox = extractProxies(mem, grid, cfg.proxy);
    const std::vector<Candidate> chosen = {c[s.index]};
    double sum = 0;
    for (const ObjectCredit& k : credit) {
      ASSERT_LT(k.object, objs.size());
      EXPECT_GE(objs[k.object].weight, cfg.tau_conf);
      EXPECT_GT(k.voxels, 0);
      std::vector<ObjectProxy> one;
      for (const auto& p : prox)
        if (static_cast<std::size_t>(p.object) == k.object) one.push_back(p);
      ASSERT_EQ(one.size(), 1u);
      EXPECT_DOUBLE_EQ(k.ac, proxyCoverageReference(one, grid, cam, chosen, cfg)[0]) << trial << " " << k.object;
      EXPECT_DOUBLE_EQ(k.ac, one[0].weight * static_cast<double>(k.voxels));
      sum += k.ac;
    }
    const double ac = proxyCoverageReference(prox, grid, cam, chosen, cfg)[0];
    EXPECT_NEAR(sum, ac, 1e-9 * (1 + ac)) << trial;
    if (s.reason == SelectionReason::kFallback) {
      EXPECT_TRUE(credit.empty()) << trial;
    }
    credited_steps += !credit.empty();
    multi += credit.size() > 1;
  }
  EXPECT_GT(credited_steps, 4);
  EXPECT_GT(multi, 0);
}

TEST_F(SelectFixture, ChairSeenFromTheFrontIsCompletedFromBehind) {
  // A chair-sized object at (2, 2, 0.5) seen from −x: its far (+x) side is UNK.
  const Vec3d x(2, 2, 0.5);
  for (int z = 0; z < g.dims().z(); ++z)
    for (int y = 0; y < g.dims().y(); ++y)
      for (int xx = 0; xx < g.dims().x(); ++xx) {
        const Vec3d c = g.center({xx, y, z});
        if ((c - x).cwiseAbs().maxCoeff() < 0.25)
          g.set({xx, y, z}, c.x() < x.x() - 0.2 ? VoxelState::kOccupied : VoxelState::kUnknown);
        else if (c.x() > x.x() && (c - x).cwiseAbs().maxCoeff() < 0.6)
          g.set({xx, y, z}, VoxelState::kUnknown);
      }
  ObjectMemory mem;
  Frame f;
  f.camera = cam;
  f.depth = DepthImage(cam.width, cam.height, 1, 0.f);
  f.instance = InstanceImage(cam.width, cam.height, 1, -1);
  f.T_W_C = lookAt(Vec3f(0.5f, 2.f, 0.5f), Vec3f(1, 0, 0));
  for (int v = 60; v < 110; ++v)
    for (int uu = 125; uu < 175; ++uu) f.depth.at(uu, v) = 1.28f;  // the chair's front at x = 1.78
  mem.update({Detection{120, 55, 180, 115, "chair", 0.9f}}, f);
  ASSERT_EQ(mem.objects().size(), 1u);
  // Four candidates at equal geometric gain around the chair, all looking at it.
  const Vec3f xc = x.cast<float>();
  std::vector<Candidate> c = {looking({0.8f, 2.f, 1.2f}, xc), looking({2.f, 0.8f, 1.2f}, xc), looking({3.2f, 2.f, 1.2f}, xc),
                              looking({2.f, 3.2f, 1.2f}, xc)};
  OccamViewSelector sel;
  const Selection s = sel.select(SelectionContext{g, cam, &mem, Pose::Identity(), 0}, c);
  EXPECT_EQ(s.index, 2u) << "the view of the chair's back wins";
  EXPECT_EQ(s.reason, SelectionReason::kObjectCoverage);
  const auto prox = extractProxies(mem, g);
  const auto ac = proxyCoverageReference(prox, g, cam, c, sel.config());
  EXPECT_LT(ac[0], ac[2]) << "the front view sees only the unknown top";
  EXPECT_GT(ac[2], ac[1]);
  // The chair against a wall (OCC at x = 2.4): no candidate behind the wall gets credit.
  for (int z = 0; z < g.dims().z(); ++z)
    for (int y = 0; y < g.dims().y(); ++y) g.set({g.voxelAt(Vec3d(2.42, 0, 0)).x, y, z}, VoxelState::kOccupied);
  const auto ac_wall = proxyCoverageReference(extractProxies(mem, g), g, cam, c, sel.config());
  EXPECT_EQ(ac_wall[2], 0.0);
  EXPECT_EQ(proxyCoverage(extractProxies(mem, g), g, cam, c, sel.config()), ac_wall);
}

}  // namespace
}  // namespace occamview
