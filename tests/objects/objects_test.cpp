// Detectors and the object memory: oracle boxes and scores, the noise model, depth clustering
// against background, merging, proxies; YOLOX on the real TUM frame and on Sweet Home 3D renders.

#include <gtest/gtest.h>

#include <filesystem>
#include <set>

#include "occamview/core/error.h"
#include "occamview/core/png_io.h"
#include "occamview/objects/external_detector.h"
#include "occamview/objects/object_memory.h"
#include "occamview/objects/onnx_detector.h"
#include "occamview/scene/primitives.h"
#include "occamview/scene/sh3d_importer.h"
#include "occamview/sim/simulator.h"
#include "test_utils.h"

namespace occamview {
namespace {

Frame tumFrame() {
  const std::string dir = test::sharedDir() + "/data/rgbd/";
  Frame f;
  f.rgb = readPng8(dir + "TUM_color.png");
  const auto d16 = readPng16(dir + "TUM_depth.png");
  f.depth = DepthImage(d16.width(), d16.height(), 1, 0.f);
  for (int y = 0; y < d16.height(); ++y)
    for (int x = 0; x < d16.width(); ++x) f.depth.at(x, y) = d16.at(x, y) / 5000.f;
  f.camera = PinholeCamera{640, 480, 525.f, 525.f, 319.5f, 239.5f};
  f.T_W_C = Pose::Identity();
  return f;
}

bool haveTum() { return std::filesystem::exists(test::sharedDir() + "/data/rgbd/TUM_color.png"); }
std::string modelPath() { return test::sharedDir() + "/models/yolox_nano.onnx"; }

std::vector<std::string> classesOf(const Scene& s, std::vector<std::uint8_t>& structural) {
  std::vector<std::string> c;
  for (const auto& o : s.objects) {
    c.push_back(o.class_name);
    structural.push_back(o.structural);
  }
  return c;
}

TEST(OracleDetector, OneBoxPerVisibleObjectWithAreaAndTruncationScore) {
  const Scene s = makeBoxRoom();
  const Simulator sim(s);
  std::vector<std::uint8_t> st;
  const auto cls = classesOf(s, st);
  OracleDetector det(cls, st);
  // Looking at the cube from 1.5 m: one detection, label "box", the box of its pixels.
  const Frame f = sim.render(lookAt(Vec3f(1.0f, 1.25f, 0.6f), Vec3f(1, 0, -0.1f).normalized()));
  const auto d = det.detect(f, 0);
  ASSERT_EQ(d.size(), 1u);
  EXPECT_EQ(d[0].label, "box");
  EXPECT_EQ(d[0].instance, 6);
  long area = 0;
  int x0 = 1 << 30, x1 = -1;
  for (int y = 0; y < f.instance.height(); ++y)
    for (int x = 0; x < f.instance.width(); ++x)
      if (f.instance.at(x, y) == 6) { ++area; x0 = std::min(x0, x); x1 = std::max(x1, x); }
  EXPECT_EQ(d[0].x0, x0);
  EXPECT_EQ(d[0].x1, x1 + 1);
  EXPECT_NEAR(d[0].score, 1.0 - std::exp(-area / 1020.0), 1e-6);  // not truncated
  // Farther away it is smaller and scores lower; truncated at the border it scores lower too.
  const auto far = det.detect(sim.render(lookAt(Vec3f(0.3f, 1.25f, 0.6f), Vec3f(1, 0, -0.1f).normalized())), 0);
  ASSERT_EQ(far.size(), 1u);
  EXPECT_LT(far[0].score, d[0].score);
  // Structural instances are never boxes.
  const auto walls = det.detect(sim.render(lookAt(Vec3f(1.0f, 1.5f, 1.5f), Vec3f(-1, 0, 0))), 0);
  EXPECT_TRUE(walls.empty());
}

TEST(OracleDetector, RealisticNoiseIsSeededAndChangesBoxes) {
  const Scene s = makeBoxRoom();
  const Simulator sim(s);
  std::vector<std::uint8_t> st;
  const auto cls = classesOf(s, st);
  OracleDetectorConfig cfg = OracleDetectorConfig::realistic();
  cfg.seed = 4;
  OracleDetector a(cls, st, cfg), b(cls, st, cfg);
  OracleDetector exact(cls, st);
  const Frame f = sim.render(lookAt(Vec3f(1.0f, 1.25f, 0.6f), Vec3f(1, 0, -0.1f).normalized()));
  int differs = 0, total = 0;
  for (int t = 0; t < 50; ++t) {
    const auto da = a.detect(f, t), db = b.detect(f, t), de = exact.detect(f, t);
    ASSERT_EQ(da.size(), db.size());
    for (std::size_t i = 0; i < da.size(); ++i) {
      EXPECT_EQ(da[i].x0, db[i].x0);
      EXPECT_EQ(da[i].score, db[i].score);
    }
    total += static_cast<int>(da.size());
    if (da.size() != de.size() || (!da.empty() && (da[0].x0 != de[0].x0 || da[0].score != de[0].score))) ++differs;
  }
  EXPECT_GT(differs, 40);
  EXPECT_GT(total, 30);  // misses 15 %, adds false positives: about one box a frame
}

TEST(ObjectMemory, CentroidIgnoresTheBackgroundHalfOfTheBox) {
  // A rendered frame: the cube in front of a far wall; the box padded to twice the cube's width,
  // so about half its valid pixels are wall behind it.
  const Scene s = makeBoxRoom();
  const Simulator sim(s);
  const Frame f = sim.render(lookAt(Vec3f(1.0f, 1.25f, 0.6f), Vec3f(1, 0, -0.1f).normalized()));
  std::vector<std::uint8_t> st;
  const auto cls = classesOf(s, st);
  OracleDetector det(cls, st);
  Detection d = det.detect(f, 0).at(0);
  const float w = d.x1 - d.x0;
  d.x0 = std::max(0.f, d.x0 - w / 2);
  d.x1 = std::min<float>(f.camera.width, d.x1 + w / 2);
  d.y0 = std::max(0.f, d.y0 - w / 4);
  ObjectMemory mem;
  const auto pts = mem.clusterOf(d, f);
  ASSERT_GT(pts.cluster_W.size(), 20u);
  EXPECT_LT(pts.cluster_W.size(), pts.valid * 3 / 4) << "the background was not all taken";
  ASSERT_EQ(mem.update({d}, f), 1);
  const ObjectEntry& o = mem.objects()[0];
  // The cube [2.5, 3] × [1, 1.5] × [0, 0.5], seen from its front (x = 2.5) and top; none of the
  // wall behind it (x = 4) is kept. The floor in front of it, inside the box and the depth band,
  // may be.
  EXPECT_NEAR(o.centroid_W.x(), 2.6, 0.15);
  EXPECT_NEAR(o.centroid_W.y(), 1.25, 0.05);
  EXPECT_LT(o.centroid_W.z(), 0.55);
  for (const auto& p : pts.cluster_W) EXPECT_LT(p.x(), 3.6);
}

TEST(ObjectMemory, MergesByLabelAndDistanceWithMaxWeight) {
  const Scene s = makeBoxRoom();
  const Simulator sim(s);
  std::vector<std::uint8_t> st;
  const auto cls = classesOf(s, st);
  OracleDetector det(cls, st);
  ObjectMemory mem;
  const Frame f1 = sim.render(lookAt(Vec3f(1.0f, 1.25f, 0.6f), Vec3f(1, 0, -0.1f).normalized()));
  const Frame f2 = sim.render(lookAt(Vec3f(2.75f, 2.6f, 0.9f), Vec3f(0, -1, -0.3f).normalized()));
  Detection d1 = det.detect(f1, 0).at(0);
  Detection d2 = det.detect(f2, 1).at(0);
  d1.score = 0.4f;
  d2.score = 0.7f;
  mem.update({d1}, f1);
  const Vec3d c1 = mem.objects()[0].centroid_W;
  mem.update({d2}, f2);
  ASSERT_EQ(mem.objects().size(), 1u) << "two views of one cube merge";
  const ObjectEntry& o = mem.objects()[0];
  EXPECT_EQ(o.observations, 2);
  EXPECT_FLOAT_EQ(static_cast<float>(o.weight), 0.7f);
  EXPECT_NE(o.centroid_W, c1);
  EXPECT_LE(o.extent_min_W.x(), 2.55);  // the union of both extents
  EXPECT_GE(o.extent_max_W.y(), 1.45);
  // Another label, or too far away: a new object.
  Detection d3 = d1;
  d3.label = "chair";
  mem.update({d3}, f1);
  EXPECT_EQ(mem.objects().size(), 2u);
  ObjectMemoryConfig tight;
  tight.merge_distance_m = 0.05;
  ObjectMemory strict(tight);
  strict.update({d1}, f1);
  strict.update({d2}, f2);
  EXPECT_EQ(strict.objects().size(), 2u);
  // Too few valid depth pixels: dropped.
  Frame empty = f1;
  empty.depth = DepthImage(f1.depth.width(), f1.depth.height(), 1, 0.f);
  EXPECT_EQ(mem.update({d1}, empty), 0);
}

TEST(ObjectMemory, RealFrameChairCentroid) {
  if (!haveTum()) GTEST_SKIP() << "no ../shared/data/rgbd";
  const Frame f = tumFrame();
  if (!std::filesystem::exists(modelPath()) || !OnnxDetector::available()) GTEST_SKIP() << "no YOLOX model or OpenCV DNN";
  OnnxDetector det({modelPath()});
  const auto dets = det.detect(f, 0);
  int chairs = 0;
  ObjectMemory mem;
  for (const auto& d : dets) {
    if (d.label != "chair") continue;
    ++chairs;
    EXPECT_GT(d.score, 0.5f);
    const auto pts = mem.clusterOf(d, f);
    ASSERT_GT(pts.cluster_W.size(), 100u);
    // The chair's cluster is nearer than the median of everything in its box (background behind).
    std::vector<double> z;
    for (const auto& p : pts.cluster_W) z.push_back(p.z());
    std::sort(z.begin(), z.end());
    EXPECT_LT(z[z.size() / 2], 4.0);
    EXPECT_GT(z.front(), 0.3);
  }
  EXPECT_EQ(chairs, 2) << "the README: two chairs at 0.87";
  EXPECT_EQ(mem.update(dets, f), static_cast<int>(dets.size()));
}

TEST(OnnxDetector, FindsFurnitureOnSweetHome3dRenders) {
  if (!std::filesystem::exists(modelPath()) || !OnnxDetector::available()) GTEST_SKIP() << "no YOLOX model or OpenCV DNN";
  const std::string jar = Sh3dLibrary::defaultJarPath();
  if (!std::filesystem::exists(jar)) GTEST_SKIP() << "no Sweet Home 3D jar";
  const Scene s = Sh3dLibrary(jar).importHome("2BedroomApartment");
  SimulatorConfig sc;
  sc.camera = PinholeCamera::fromHfov(640, 480, 70 * 3.14159265 / 180);
  const Simulator sim(s, sc);
  OnnxDetector det({modelPath()});
  std::set<std::string> labels;
  for (const auto& cam : s.cameras) {
    for (const auto& d : det.detect(sim.render(cam.T_W_C), 0)) labels.insert(d.label);
  }
  const bool furniture = labels.count("chair") || labels.count("bed") || labels.count("couch") || labels.count("dining table");
  EXPECT_TRUE(furniture) << labels.size() << " labels";
}

TEST(OnnxDetector, MissingModelIsAClearError) {
  if (!OnnxDetector::available()) GTEST_SKIP() << "no OpenCV DNN";
  try {
    OnnxDetector det({"/nonexistent/yolox.onnx"});
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/yolox.onnx"), std::string::npos);
  }
  test::TempDir dir;
  const std::string bad = dir.str("bad.onnx");
  std::FILE* fp = std::fopen(bad.c_str(), "w");
  std::fputs("not a model", fp);
  std::fclose(fp);
  EXPECT_THROW(OnnxDetector({bad}), FormatError);
  if (std::filesystem::exists(modelPath())) {  // a query no COCO class answers (needs a readable model path)
    EXPECT_THROW(OnnxDetector({modelPath(), 0.3, 0.45, 416, {"spaceship"}}), ConfigError);
  }
}

TEST(ExternalDetector, JsonLinesTimeoutsCrashesAndMalformedReplies) {
  test::TempDir dir;
  Frame f;
  f.rgb = ImageRgb8(32, 24, 3, 100);
  ExternalDetectorConfig cfg;
  cfg.image_dir = dir.str("img");
  cfg.queries = {"chair"};
  cfg.timeout_s = 1.0;
  // A well-behaved client: one box per request, echoing the frame number into the score.
  cfg.command = "while read -r line; do echo '{\"detections\": [{\"box\": [1, 2, 10, 12], \"label\": \"chair\", \"score\": 0.75}]}'; done";
  {
    ExternalDetector d(cfg);
    for (int t = 0; t < 3; ++t) {
      const auto r = d.detect(f, t);
      ASSERT_EQ(r.size(), 1u);
      EXPECT_EQ(r[0].label, "chair");
      EXPECT_FLOAT_EQ(r[0].x1, 10.f);
      EXPECT_FLOAT_EQ(r[0].score, 0.75f);
    }
    EXPECT_TRUE(std::filesystem::exists(dir.str("img/frame_000002.png")));
    EXPECT_TRUE(d.takeErrors().empty());
  }
  cfg.command = "read -r line; echo 'not json'; read -r line; exit 3";
  {
    ExternalDetector d(cfg);
    EXPECT_TRUE(d.detect(f, 0).empty());  // malformed
    EXPECT_TRUE(d.detect(f, 1).empty());  // crash
    EXPECT_EQ(d.takeErrors().size(), 2u);
    EXPECT_TRUE(d.detect(f, 2).empty());  // restarted: malformed again, no crash of ours
  }
  cfg.command = "read -r line; sleep 5";
  cfg.timeout_s = 0.3;
  {
    ExternalDetector d(cfg);
    EXPECT_TRUE(d.detect(f, 0).empty());
    const auto e = d.takeErrors();
    ASSERT_EQ(e.size(), 1u);
    EXPECT_NE(e[0].find("no reply"), std::string::npos);
  }
}

TEST(Proxies, UnknownVoxelsInTheClampedNeighbourhood) {
  OccupancyGrid g(Aabb{Vec3f::Zero(), Vec3f(3.f, 3.f, 3.f)}, OccupancyGridConfig{});
  ObjectEntry e;
  e.centroid_W = Vec3d(1.5, 1.5, 1.5);
  e.extent_min_W = Vec3d(1.4, 1.0, 1.45);
  e.extent_max_W = Vec3d(1.6, 2.0, 1.55);  // r = (0.2, 1.0, 0.1)
  e.label = "chair";
  e.weight = 0.9;
  ObjectMemory mem;
  mem.setObjects({e});
  ProxyConfig cfg;
  cfg.padding_m = 0.1;
  cfg.h_min_m = 0.2;
  cfg.h_max_m = 0.4;  // h = (0.2, 0.4, 0.2)
  // Everything unknown: the proxy is the whole neighbourhood, 8 × 16 × 8 voxel centres.
  auto p = extractProxies(mem, g, cfg);
  ASSERT_EQ(p.size(), 1u);
  EXPECT_EQ(p[0].voxels.size(), 8u * 16u * 8u);
  for (std::size_t k = 0; k < p[0].voxels.size(); ++k) {
    const Vec3d c = p[0].centers_W[k];
    EXPECT_LE(std::abs(c.x() - 1.5), 0.2 + 1e-9);
    EXPECT_LE(std::abs(c.y() - 1.5), 0.4 + 1e-9);
    if (!p[0].normals_W[k].isZero()) EXPECT_NEAR(p[0].normals_W[k].dot((c - e.centroid_W).normalized()), 1.0, 1e-12);
  }
  // Known voxels are not proxies; the centroid's own voxel has no outward direction.
  g.set(g.voxelAt(Vec3d(1.4, 1.5, 1.5)), VoxelState::kFree);
  g.set(g.voxelAt(Vec3d(1.6, 1.5, 1.5)), VoxelState::kOccupied);
  p = extractProxies(mem, g, cfg);
  EXPECT_EQ(p[0].voxels.size(), 8u * 16u * 8u - 2u);
  int zero = 0;
  for (const auto& n : p[0].normals_W) zero += n.isZero();
  EXPECT_EQ(zero, 1);
}

}  // namespace
}  // namespace occamview
