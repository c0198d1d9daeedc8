// The evaluation cache: an entry reproduces the preparation bit for bit, a corrupt, truncated or
// foreign entry is recomputed (never trusted), a changed scene misses, and the size bound evicts
// the least recently used entries.

#include "occamview/eval/eval_cache.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <thread>

#include "occamview/core/error.h"
#include "occamview/scene/primitives.h"
#include "occamview/sim/simulator.h"
#include "test_utils.h"

namespace occamview {
namespace {

namespace fs = std::filesystem;

EvalConfig smallEval() {
  EvalConfig c;
  c.gt_density_per_m2 = 0;
  c.gt_points = 4000;
  c.render_views = 3;
  return c;
}

Scene boxRoom() { return makeBoxRoom(BoxRoomConfig{Vec3f(5.f, 4.f, 2.5f), true, Vec3f(3.f, 1.5f, 0.f), 0.6f}); }

template <typename T>
bool sameBytes(const std::vector<T>& a, const std::vector<T>& b) {
  return a.size() == b.size() && (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0);
}

void expectSamePreparation(const EvalPreparation& a, const EvalPreparation& b) {
  EXPECT_TRUE(sameBytes(a.gt.points, b.gt.points));
  EXPECT_TRUE(sameBytes(a.gt.normals, b.gt.normals));
  EXPECT_TRUE(sameBytes(a.gt.instance, b.gt.instance));
  EXPECT_TRUE(sameBytes(a.observable, b.observable));
  EXPECT_TRUE(sameBytes(a.space.reachable, b.space.reachable));
  EXPECT_EQ(a.space.dims, b.space.dims);
  EXPECT_EQ(a.space.origin_W, b.space.origin_W);
  EXPECT_EQ(a.space.voxel_m, b.space.voxel_m);
  EXPECT_EQ(a.space.count, b.space.count);
  ASSERT_EQ(a.view_poses.size(), b.view_poses.size());
  for (std::size_t i = 0; i < a.view_poses.size(); ++i) EXPECT_EQ(a.view_poses[i].matrix(), b.view_poses[i].matrix());
}

void expectSameEvaluator(const Evaluator& a, const Evaluator& b) {
  EXPECT_TRUE(sameBytes(a.gt().points, b.gt().points));
  EXPECT_TRUE(sameBytes(a.observable(), b.observable()));
  ASSERT_EQ(a.heldOutViews().size(), b.heldOutViews().size());
  for (std::size_t i = 0; i < a.heldOutViews().size(); ++i) {
    EXPECT_TRUE(sameBytes(a.heldOutViews()[i].rgb.values(), b.heldOutViews()[i].rgb.values()));
    EXPECT_TRUE(sameBytes(a.heldOutViews()[i].depth.values(), b.heldOutViews()[i].depth.values()));
  }
  // The same metrics for a map-like point set (the GT shifted by 2 cm).
  std::vector<Vec3f> recon = a.gt().points;
  for (auto& p : recon) p.z() += 0.02f;
  const EvalMetrics ma = a.evaluatePoints(recon), mb = b.evaluatePoints(recon);
  EXPECT_EQ(ma.observable.completion_cm, mb.observable.completion_cm);
  EXPECT_EQ(ma.observable.completion_ratio_pct, mb.observable.completion_ratio_pct);
  EXPECT_EQ(ma.objects_observable.completion_cm, mb.objects_observable.completion_cm);
}

TEST(EvalCache, AnEntryGivesTheEvaluatorOfAFreshPreparationBitForBit) {
  const Scene scene = boxRoom();
  const Simulator sim(scene);
  test::TempDir dir;
  const EvalCache cache(dir.str("cache"));
  const Evaluator fresh(scene, sim, smallEval());
  EXPECT_EQ(fresh.cacheOutcome(), CacheOutcome::kOff);
  const Evaluator first(scene, sim, smallEval(), &cache);
  EXPECT_EQ(first.cacheOutcome(), CacheOutcome::kMiss);
  EXPECT_TRUE(first.cacheError().empty()) << first.cacheError();
  const Evaluator second(scene, sim, smallEval(), &cache);
  EXPECT_EQ(second.cacheOutcome(), CacheOutcome::kHit);
  expectSameEvaluator(fresh, first);
  expectSameEvaluator(fresh, second);
  // Only the entry is left in the directory (no temporary file).
  int files = 0;
  for (const auto& e : fs::directory_iterator(dir.path() / "cache")) {
    ++files;
    EXPECT_EQ(e.path().filename().string().rfind("eval-", 0), 0u) << e.path();
  }
  EXPECT_EQ(files, 1);
}

TEST(EvalCache, EncodeDecodeRoundTripAndEveryDamagedEntryIsRefused) {
  const Scene scene = boxRoom();
  const Simulator sim(scene);
  const EvalPreparation p = prepareEvaluation(scene, sim.raycaster(), smallEval());
  const std::string d = evalPreparationDescriptor(scene, smallEval());
  const std::string bytes = encodeEvalPreparation(d, p);
  expectSamePreparation(decodeEvalPreparation(bytes, d), p);
  // Any truncation, any flipped byte (header, descriptor, checksum, payload), another descriptor.
  for (std::size_t cut : {std::size_t{0}, std::size_t{5}, std::size_t{40}, bytes.size() / 2, bytes.size() - 1}) {
    EXPECT_THROW(decodeEvalPreparation(bytes.substr(0, cut), d), FormatError) << cut;
  }
  for (std::size_t at = 0; at < bytes.size(); at += 997) {
    std::string bad = bytes;
    bad[at] = static_cast<char>(bad[at] ^ 0x5a);
    EXPECT_THROW(decodeEvalPreparation(bad, d), FormatError) << "byte " << at;
  }
  EXPECT_THROW(decodeEvalPreparation(bytes + "x", d), FormatError);
  EvalConfig other = smallEval();
  other.gt_seed = 1;
  EXPECT_THROW(decodeEvalPreparation(bytes, evalPreparationDescriptor(scene, other)), FormatError);
}

TEST(EvalCache, ACorruptOrForeignEntryIsRecomputedAndReplaced) {
  const Scene scene = boxRoom();
  const Simulator sim(scene);
  test::TempDir dir;
  const EvalCache cache(dir.str("cache"));
  const Evaluator fresh(scene, sim, smallEval());
  const std::string d = evalPreparationDescriptor(scene, smallEval());
  const std::string path = cache.entryPath(d);
  { const Evaluator fill(scene, sim, smallEval(), &cache); }
  // Corrupt: a byte of the payload flipped in place.
  {
    std::fstream f(path, std::ios::in | std::ios::out | std::ios::binary);
    f.seekp(static_cast<std::streamoff>(fs::file_size(path) - 100));
    f.put('\x7f');
  }
  const Evaluator after_corrupt(scene, sim, smallEval(), &cache);
  EXPECT_EQ(after_corrupt.cacheOutcome(), CacheOutcome::kRejected);
  expectSameEvaluator(fresh, after_corrupt);
  EXPECT_EQ(Evaluator(scene, sim, smallEval(), &cache).cacheOutcome(), CacheOutcome::kHit) << "the entry was replaced";
  // Foreign: another setting's entry under this entry's name.
  EvalConfig other = smallEval();
  other.render_views = 1;
  const EvalCache other_cache(dir.str("other"));
  { const Evaluator fill(scene, sim, other, &other_cache); }
  fs::copy_file(other_cache.entryPath(evalPreparationDescriptor(scene, other)), path, fs::copy_options::overwrite_existing);
  const Evaluator after_foreign(scene, sim, smallEval(), &cache);
  EXPECT_EQ(after_foreign.cacheOutcome(), CacheOutcome::kRejected);
  expectSameEvaluator(fresh, after_foreign);
  // Empty file.
  std::ofstream(path, std::ios::trunc).close();
  EXPECT_EQ(Evaluator(scene, sim, smallEval(), &cache).cacheOutcome(), CacheOutcome::kRejected);
}

TEST(EvalCache, AChangedSceneOrSettingMissesAndThreadsDoNot) {
  const Scene scene = boxRoom();
  const std::string d = evalPreparationDescriptor(scene, smallEval());
  Scene moved = scene;
  moved.mesh.positions_W[0].x() += 1e-6f;
  EXPECT_NE(evalPreparationDescriptor(moved, smallEval()), d);
  Scene started = scene;
  started.start_T_W_C.translation().y() += 0.01f;
  EXPECT_NE(evalPreparationDescriptor(started, smallEval()), d);
  Scene relabelled = scene;
  relabelled.mesh.face_instance[0] += 1;
  EXPECT_NE(evalPreparationDescriptor(relabelled, smallEval()), d);
  for (auto field : {&EvalConfig::observable_voxel_m, &EvalConfig::observable_range_m, &EvalConfig::viewpoint_spacing_m}) {
    EvalConfig c = smallEval();
    c.*field *= 1.5;
    EXPECT_NE(evalPreparationDescriptor(scene, c), d);
  }
  EvalConfig threads = smallEval();
  threads.num_threads = 1;
  threads.completion_threshold_m = 0.1;  // used by evaluate(), not by the preparation
  EXPECT_EQ(evalPreparationDescriptor(scene, threads), d);
  // The moved scene's evaluator does not take the original's entry.
  test::TempDir dir;
  const EvalCache cache(dir.str("cache"));
  const Simulator sim(scene), sim_moved(moved);
  { const Evaluator fill(scene, sim, smallEval(), &cache); }
  EXPECT_EQ(Evaluator(moved, sim_moved, smallEval(), &cache).cacheOutcome(), CacheOutcome::kMiss);
}

TEST(EvalCache, TheSizeBoundEvictsTheLeastRecentlyUsed) {
  const Scene scene = boxRoom();
  const Simulator sim(scene);
  const EvalPreparation p = prepareEvaluation(scene, sim.raycaster(), smallEval());
  const std::size_t one = encodeEvalPreparation(evalPreparationDescriptor(scene, smallEval()), p).size();
  test::TempDir dir;
  const EvalCache cache(dir.str("cache"), 2 * one + one / 2);  // room for two entries
  std::vector<std::string> d;
  for (int i = 0; i < 3; ++i) d.push_back("entry " + std::to_string(i) + "\n");
  ASSERT_TRUE(cache.store(d[0], p));
  ASSERT_TRUE(cache.store(d[1], p));
  // Entry 0 used after entry 1 was written: entry 1 is the least recently used.
  fs::last_write_time(cache.entryPath(d[1]), fs::last_write_time(cache.entryPath(d[1])) - std::chrono::seconds(10));
  ASSERT_TRUE(cache.load(d[0]).has_value());
  ASSERT_TRUE(cache.store(d[2], p));
  EXPECT_TRUE(fs::exists(cache.entryPath(d[0])));
  EXPECT_FALSE(fs::exists(cache.entryPath(d[1])));
  EXPECT_TRUE(fs::exists(cache.entryPath(d[2])));
  // A bound below one entry keeps the newest.
  const EvalCache tiny(dir.str("cache"), 1);
  EXPECT_EQ(tiny.evict(), 1);
  EXPECT_TRUE(fs::exists(cache.entryPath(d[2])) || fs::exists(cache.entryPath(d[0])));
}

TEST(EvalCache, AnUnwritableDirectoryCostsOnlyTime) {
  const Scene scene = boxRoom();
  const Simulator sim(scene);
  test::TempDir dir;
  std::ofstream(dir.str("file")) << "not a directory";
  const EvalCache cache(dir.str("file/cache"));
  const Evaluator ev(scene, sim, smallEval(), &cache);
  EXPECT_EQ(ev.cacheOutcome(), CacheOutcome::kMiss);
  EXPECT_FALSE(ev.cacheError().empty());
  expectSameEvaluator(Evaluator(scene, sim, smallEval()), ev);
}

TEST(EvalCache, TheDefaultDirectoryFollowsXdg) {
  const char* old_xdg = std::getenv("XDG_CACHE_HOME");
  const std::string keep = old_xdg ? old_xdg : "";
  setenv("XDG_CACHE_HOME", "/somewhere", 1);
  EXPECT_EQ(defaultCacheDir(), "/somewhere/occamview");
  setenv("XDG_CACHE_HOME", "relative", 1);  // not absolute: ignored, as the XDG rule says
  if (std::getenv("HOME")) {
    EXPECT_EQ(defaultCacheDir(), std::string(std::getenv("HOME")) + "/.cache/occamview");
  }
  if (old_xdg)
    setenv("XDG_CACHE_HOME", keep.c_str(), 1);
  else
    unsetenv("XDG_CACHE_HOME");
  CacheOptions off;
  off.enabled = false;
  EXPECT_FALSE(EvalCache::open(off).has_value());
}

}  // namespace
}  // namespace occamview
