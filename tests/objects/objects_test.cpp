// Detectors and the object memory: oracle boxes and scores, the noise model, depth clustering
// against background, merging, proxies; YOLOX on the real TUM frame and on Sweet Home 3D renders.

#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <future>
#include <nlohmann/json.hpp>
#include <random>
#include <set>
#include <thread>

#include "occamview/core/error.h"
#include "occamview/core/png_io.h"
#include "occamview/objects/detection_score.h"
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
      if (f.instance.at(x, y) == 6) {
        ++area;
        x0 = std::min(x0, x);
        x1 = std::max(x1, x);
      }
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

TEST(OracleDetector, BoxesEqualAPerPixelScanOnRandomInstanceImages) {
  // Blobs and runs of ids (and unknown ids, structure, background) on random images: every box,
  // area-based score and order equals the per-pixel definition.
  std::mt19937 rng(21);
  const std::vector<std::string> cls = {"wall", "chair", "table", "lamp", "bed"};
  const std::vector<std::uint8_t> structural = {1, 0, 0, 0, 0};
  OracleDetectorConfig cfg;
  cfg.min_area_px = 5;
  cfg.score_threshold = 0;
  OracleDetector det(cls, structural, cfg);
  for (int trial = 0; trial < 50; ++trial) {
    Frame f;
    const int w = 7 + static_cast<int>(rng() % 60), h = 5 + static_cast<int>(rng() % 40);
    f.instance = InstanceImage(w, h, 1, -1);
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) {
        const bool run = x > 0 && rng() % 4 != 0;  // mostly runs, sometimes a new id
        f.instance.at(x, y) = run ? f.instance.at(x - 1, y) : static_cast<std::int32_t>(rng() % 7) - 1;  // −1 … 5 (5: no class)
      }
    std::vector<std::array<int, 5>> ref(cls.size(), {1 << 30, 1 << 30, -1, -1, 0});
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) {
        const int id = f.instance.at(x, y);
        if (id < 0 || id >= static_cast<int>(cls.size()) || structural[static_cast<std::size_t>(id)]) continue;
        auto& b = ref[static_cast<std::size_t>(id)];
        b = {std::min(b[0], x), std::min(b[1], y), std::max(b[2], x), std::max(b[3], y), b[4] + 1};
      }
    const auto d = det.detect(f, trial);
    std::size_t k = 0;
    for (std::size_t id = 0; id < cls.size(); ++id) {
      const auto& b = ref[id];
      if (b[4] < cfg.min_area_px) continue;
      ASSERT_LT(k, d.size()) << trial;
      EXPECT_EQ(d[k].instance, static_cast<std::int32_t>(id));
      EXPECT_EQ(d[k].label, cls[id]);
      EXPECT_EQ(d[k].x0, b[0]);
      EXPECT_EQ(d[k].y0, b[1]);
      EXPECT_EQ(d[k].x1, b[2] + 1);
      EXPECT_EQ(d[k].y1, b[3] + 1);
      const int sides = (b[0] == 0) + (b[1] == 0) + (b[2] == w - 1) + (b[3] == h - 1);
      EXPECT_FLOAT_EQ(d[k].score, static_cast<float>((1.0 - std::exp(-b[4] / cfg.area_scale_px)) *
                                                     (1.0 - cfg.truncation_penalty * sides / 4.0)));
      ++k;
    }
    EXPECT_EQ(k, d.size()) << trial;
  }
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

// The box room seen from inside (the frame the cluster tests share), one depth pixel in `one_in`
// made invalid by rng.
Frame boxRoomFrameWithHoles(std::mt19937& rng, unsigned one_in) {
  const Scene s = makeBoxRoom();
  const Simulator sim(s);
  Frame f = sim.render(lookAt(Vec3f(1.0f, 1.25f, 0.6f), Vec3f(1, 0, -0.1f).normalized()));
  for (auto& v : f.depth.values())
    if (rng() % one_in == 0) v = 0;
  return f;
}

// A detection box: its corner from U and V, its sides in [min_side, 200] × [min_side, 150].
Detection randomBox(std::mt19937& rng, std::uniform_real_distribution<float>& U, std::uniform_real_distribution<float>& V,
                    float min_side) {
  Detection d;
  d.x0 = U(rng);
  d.x1 = d.x0 + std::uniform_real_distribution<float>(min_side, 200.f)(rng);
  d.y0 = V(rng);
  d.y1 = d.y0 + std::uniform_real_distribution<float>(min_side, 150.f)(rng);
  return d;
}

TEST(ObjectMemory, ClusterEqualsItsPerPixelDefinition) {
  // clusterOf against the rule written out pixel by pixel: valid pixels of the box; d_c = the
  // median (sorted copy) of those whose coordinates lie in the central part (all when none);
  // kept: |depth − d_c| ≤ band, in row-major order. Random fractional boxes, some past the image,
  // on a frame with holes in its depth.
  std::mt19937 rng(11);
  const Frame f = boxRoomFrameWithHoles(rng, 7);
  ObjectMemoryConfig cfg;
  cfg.min_valid_pixels = 5;
  const ObjectMemory mem(cfg);
  const int w = f.depth.width(), h = f.depth.height();
  std::uniform_real_distribution<float> U(-20.f, static_cast<float>(w) + 20.f), V(-20.f, static_cast<float>(h) + 20.f);
  int nonempty = 0;
  for (int t = 0; t < 300; ++t) {
    const Detection d = randomBox(rng, U, V, 0.5f);
    struct Px {
      float depth;
      int x, y;
    };
    std::vector<Px> px;
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x)
        if (x >= std::floor(d.x0) && x < std::ceil(d.x1) && y >= std::floor(d.y0) && y < std::ceil(d.y1) && f.depth.at(x, y) > 0)
          px.push_back({f.depth.at(x, y), x, y});
    const auto got = mem.clusterOf(d, f);
    ASSERT_EQ(got.valid, px.size()) << t;
    if (static_cast<int>(px.size()) < cfg.min_valid_pixels) {
      EXPECT_TRUE(got.cluster_W.empty()) << t;
      continue;
    }
    const double bw = d.x1 - d.x0, bh = d.y1 - d.y0, m = (1.0 - cfg.center_fraction) / 2;
    std::vector<float> central;
    for (const Px& p : px)
      if (p.x >= d.x0 + m * bw && p.x < d.x1 - m * bw && p.y >= d.y0 + m * bh && p.y < d.y1 - m * bh) central.push_back(p.depth);
    if (central.empty())
      for (const Px& p : px) central.push_back(p.depth);
    std::sort(central.begin(), central.end());
    const double dc = central[central.size() / 2];
    const double band =
        std::clamp(0.5 * std::max(bw / f.camera.fx, bh / f.camera.fy) * dc, cfg.depth_band_min_m, cfg.depth_band_max_m);
    std::vector<Vec3d> want;
    for (const Px& p : px)
      if (std::abs(p.depth - dc) <= band)
        want.push_back(
            (f.T_W_C * f.camera.unproject(Vec2f(static_cast<float>(p.x), static_cast<float>(p.y)), p.depth)).cast<double>());
    ASSERT_EQ(got.cluster_W.size(), want.size()) << t;
    for (std::size_t i = 0; i < want.size(); ++i) ASSERT_EQ(got.cluster_W[i], want[i]) << t << " " << i;
    nonempty += !want.empty();
  }
  EXPECT_GT(nonempty, 100);
}

TEST(ObjectMemory, UpdateTakesThePercentilesOfClusterOf) {
  // update() keeps the cluster per axis in float; its new entry must be what clusterOf's points
  // give: the 10th / 50th / 90th percentiles per axis (double) and their count.
  std::mt19937 rng(19);
  const Frame f = boxRoomFrameWithHoles(rng, 5);
  ObjectMemoryConfig cfg;
  cfg.min_valid_pixels = 5;
  const int w = f.depth.width(), h = f.depth.height();
  std::uniform_real_distribution<float> U(-10.f, static_cast<float>(w)), V(-10.f, static_cast<float>(h));
  int checked = 0, large = 0;
  for (int t = 0; t < 200; ++t) {
    Detection d = randomBox(rng, U, V, 1.f);
    d.label = "thing";
    d.score = 0.7f;
    ObjectMemory mem(cfg);
    const auto pts = mem.clusterOf(d, f);
    const int used = mem.update({d}, f);
    if (pts.cluster_W.empty()) {
      EXPECT_EQ(used, 0) << t;
      continue;
    }
    ASSERT_EQ(mem.objects().size(), 1u) << t;
    const ObjectEntry& o = mem.objects()[0];
    EXPECT_EQ(o.points, pts.cluster_W.size()) << t;
    for (int a = 0; a < 3; ++a) {
      std::vector<double> c;
      for (const auto& p : pts.cluster_W) c.push_back(p[a]);
      const auto q = percentiles3(c, {0.1, 0.5, 0.9});
      EXPECT_EQ(o.extent_min_W[a], q[0]) << t << " " << a;
      EXPECT_EQ(o.centroid_W[a], q[1]) << t << " " << a;
      EXPECT_EQ(o.extent_max_W[a], q[2]) << t << " " << a;
    }
    ++checked;
    large += pts.cluster_W.size() >= 256;  // the histogram path of the percentiles
  }
  EXPECT_GT(checked, 100);
  EXPECT_GT(large, 20);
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

// A model whose graph the YOLOX decoder cannot read is refused when the detector is made (naming
// the file and the shapes), not at the first detection after the whole setup.
TEST(OnnxDetector, AModelOfAnotherShapeIsRefusedAtStartUp) {
  const std::string yolov8 = test::sharedDir() + "/models/yolov8n_coco_fp32_cv46.onnx";
  if (!std::filesystem::exists(yolov8) || !OnnxDetector::available()) GTEST_SKIP() << "no YOLOv8n model or OpenCV DNN";
  try {
    OnnxDetector det({yolov8});
    ADD_FAILURE() << "YOLOv8n's [1, 84, N] output accepted by the YOLOX decoder";
  } catch (const FormatError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find(yolov8), std::string::npos) << msg;
    EXPECT_NE(msg.find("YOLOX"), std::string::npos) << msg;  // a graph fixed at 640 px fails to run at 416
  }
  if (std::filesystem::exists(modelPath())) {
    EXPECT_THROW(OnnxDetector({modelPath(), 0.3, 0.45, 400, {}}), ConfigError);
  }
}

// A minimal protobuf writer for the ONNX graphs below (field numbers of onnx.proto).
struct Proto {
  std::string b;
  Proto& varint(std::uint64_t v) {
    for (; v >= 0x80; v >>= 7) b += static_cast<char>((v & 0x7f) | 0x80);
    b += static_cast<char>(v);
    return *this;
  }
  Proto& num(int field, std::uint64_t v) { return varint(static_cast<std::uint64_t>(field) << 3).varint(v); }
  Proto& bytes(int field, const std::string& v) {
    return varint((static_cast<std::uint64_t>(field) << 3) | 2).varint(v.size()).raw(v);
  }
  Proto& raw(const std::string& v) {
    b += v;
    return *this;
  }
};

// A TensorProto: dims, data type (1 float, 7 int64), name, raw little-endian data.
std::string onnxTensor(const std::string& name, const std::vector<std::int64_t>& dims, int type, const std::string& data) {
  Proto t;
  for (auto d : dims) t.num(1, static_cast<std::uint64_t>(d));
  t.num(2, static_cast<std::uint64_t>(type)).bytes(8, name).bytes(9, data);
  return t.b;
}
std::string onnxValueInfo(const std::string& name, const std::vector<std::int64_t>& dims) {
  Proto shape;
  for (auto d : dims) shape.bytes(1, Proto().num(1, static_cast<std::uint64_t>(d)).b);
  const std::string tensor = Proto().num(1, 1).bytes(2, shape.b).b;
  return Proto().bytes(1, name).bytes(2, Proto().bytes(1, tensor).b).b;
}
std::string onnxNode(const std::string& op, const std::vector<std::string>& in, const std::string& out, int axis = -1) {
  Proto n;
  for (const auto& i : in) n.bytes(1, i);
  n.bytes(2, out).bytes(3, out).bytes(4, op);
  if (axis >= 0) n.bytes(5, Proto().bytes(1, "axis").num(3, static_cast<std::uint64_t>(axis)).num(20, 2).b);
  return n.b;
}
template <typename T>
std::string rawOf(const std::vector<T>& v) {
  return std::string(reinterpret_cast<const char*>(v.data()), v.size() * sizeof(T));
}

// A YOLOX-shaped graph at S = 32 (21 anchor rows of 85): row r of the head is pixel r of the
// flattened input times `head` (85 factors), so a grey input of value 114 scores 114·head[4] ×
// 114·head[5 + c]. Factors of 1/255 give probabilities; larger ones give what a graph without
// its sigmoid gives.
std::string writeYoloxShapedModel(const std::string& path, const std::vector<float>& head) {
  const std::int64_t rows = 21;
  Proto g;
  g.bytes(1, onnxNode("Flatten", {"images"}, "flat", 1));
  g.bytes(1, onnxNode("Slice", {"flat", "starts", "ends", "axes"}, "cut"));
  g.bytes(1, onnxNode("Reshape", {"cut", "shape"}, "col"));
  g.bytes(1, onnxNode("MatMul", {"col", "head"}, "out"));
  g.bytes(2, "yolox-shaped");
  g.bytes(5, onnxTensor("starts", {1}, 7, rawOf(std::vector<std::int64_t>{0})));
  g.bytes(5, onnxTensor("ends", {1}, 7, rawOf(std::vector<std::int64_t>{rows})));
  g.bytes(5, onnxTensor("axes", {1}, 7, rawOf(std::vector<std::int64_t>{1})));
  g.bytes(5, onnxTensor("shape", {3}, 7, rawOf(std::vector<std::int64_t>{1, rows, 1})));
  g.bytes(5, onnxTensor("head", {1, 85}, 1, rawOf(head)));
  g.bytes(11, onnxValueInfo("images", {1, 3, 32, 32}));
  g.bytes(12, onnxValueInfo("out", {1, rows, 85}));
  Proto m;
  m.num(1, 7).bytes(2, "occamview-test").bytes(7, g.b).bytes(8, Proto().bytes(1, "").num(2, 11).b);
  std::ofstream(path, std::ios::binary) << m.b;
  return path;
}

// A model whose outputs are not probabilities: its detections are dropped and said, never taken
// as object weights of thousands; the same graph with probability outputs detects.
TEST(OnnxDetector, ScoresThatAreNotProbabilitiesAreDroppedAndSaid) {
  if (!OnnxDetector::available()) GTEST_SKIP() << "no OpenCV DNN";
  test::TempDir dir;
  const auto& names = cocoClassNames();
  const std::size_t chair = static_cast<std::size_t>(std::find(names.begin(), names.end(), "chair") - names.begin());
  Frame f;
  f.camera = PinholeCamera::fromHfov(64, 48, 1.5);
  f.rgb = ImageRgb8(64, 48, 3);
  std::fill(f.rgb.data(), f.rgb.data() + f.rgb.size(), std::uint8_t{114});
  std::vector<float> head(85, 0.f);
  head[4] = head[5 + chair] = 1.f / 255.f;  // objectness and chair probability 114/255
  OnnxDetector good({writeYoloxShapedModel(dir.str("good.onnx"), head), 0.1, 0.45, 32, {"chair"}});
  const auto kept = good.detect(f, 0);
  ASSERT_FALSE(kept.empty());
  for (const auto& d : kept) {
    EXPECT_EQ(d.label, "chair");
    EXPECT_GE(d.score, 0.f);
    EXPECT_LE(d.score, 1.f);
  }
  EXPECT_TRUE(good.takeErrors().empty());
  head[4] = head[5 + chair] = 1.33f;  // 114 · 1.33 ≈ 152 each: a score of about 22952
  OnnxDetector raw({writeYoloxShapedModel(dir.str("raw.onnx"), head), 0.1, 0.45, 32, {"chair"}});
  EXPECT_TRUE(raw.detect(f, 7).empty());
  const auto errors = raw.takeErrors();
  ASSERT_EQ(errors.size(), 1u);
  EXPECT_NE(errors[0].find("not probabilities"), std::string::npos) << errors[0];
  EXPECT_NE(errors[0].find("frame 7"), std::string::npos) << errors[0];
  EXPECT_NE(errors[0].find("raw.onnx"), std::string::npos) << errors[0];
}

std::string yolov8Path() { return test::sharedDir() + "/models/yolov8n_coco_fp32_cv46.onnx"; }

// YOLOv8n (anchor-free head, centred RGB letterbox) finds the two chairs of the real TUM frame.
TEST(OnnxDetector, Yolov8FindsTheChairsOfTheTumFrame) {
  if (!haveTum()) GTEST_SKIP() << "no ../shared/data/rgbd";
  if (!std::filesystem::exists(yolov8Path()) || !OnnxDetector::available()) GTEST_SKIP() << "no YOLOv8n model or OpenCV DNN";
  OnnxDetectorConfig c;
  c.model_path = yolov8Path();
  c.family = OnnxFamily::kYolov8;
  OnnxDetector det(c);
  EXPECT_EQ(det.name(), "yolov8");
  const Frame f = tumFrame();
  int chairs = 0;
  for (const auto& d : det.detect(f, 0)) {
    if (d.label != "chair" || d.score < 0.5f) continue;
    ++chairs;
    // Inside the image, a chair-sized box (not a sliver, not the whole frame).
    EXPECT_GE(d.x0, 0.f);
    EXPECT_LE(d.x1, 640.f);
    EXPECT_GT((d.x1 - d.x0) * (d.y1 - d.y0), 0.01f * 640 * 480);
    EXPECT_LT((d.x1 - d.x0) * (d.y1 - d.y0), 0.5f * 640 * 480);
  }
  EXPECT_EQ(chairs, 2);
  EXPECT_EQ(onnxModelLicence(yolov8Path()).rfind("AGPL-3.0", 0), 0u) << onnxModelLicence(yolov8Path());
}

// A YOLOX graph offered as YOLOv8 is refused when the detector is made, naming what is missing.
TEST(OnnxDetector, AYoloxGraphIsNotAYolov8) {
  if (!std::filesystem::exists(modelPath()) || !OnnxDetector::available()) GTEST_SKIP() << "no YOLOX model or OpenCV DNN";
  OnnxDetectorConfig c;
  c.model_path = modelPath();
  c.family = OnnxFamily::kYolov8;
  try {
    OnnxDetector det(c);
    ADD_FAILURE() << "YOLOX accepted as YOLOv8";
  } catch (const FormatError& e) {
    EXPECT_NE(std::string(e.what()).find("'dist' and 'scores'"), std::string::npos) << e.what();
  }
  EXPECT_EQ(onnxModelLicence("/nonexistent.onnx"), "");
}

TEST(DetectionScore, GroundTruthBoxesAreThePixelBoundsOfEligibleInstances) {
  InstanceImage img(10, 8, 1, -1);
  for (int y = 2; y < 5; ++y)
    for (int x = 1; x < 4; ++x) img.at(x, y) = 0;  // 9 px of instance 0
  img.at(7, 7) = 1;                                // 1 px of instance 1
  for (int x = 0; x < 10; ++x) img.at(x, 0) = 2;   // a wall
  const std::vector<std::string> cls = {"chair", "sofa", "wall"};
  const auto g = groundTruthBoxes(img, cls, {1, 1, 0}, 1);
  ASSERT_EQ(g.size(), 2u);
  EXPECT_EQ(g[0].x0, 1.f);
  EXPECT_EQ(g[0].x1, 4.f);
  EXPECT_EQ(g[0].y0, 2.f);
  EXPECT_EQ(g[0].y1, 5.f);
  EXPECT_EQ(g[0].area_px, 9);
  EXPECT_EQ(g[1].label, "sofa");
  EXPECT_EQ(groundTruthBoxes(img, cls, {1, 1, 0}, 2).size(), 1u);  // the 1-px sofa is below the area
  EXPECT_TRUE(labelMatches("couch", "sofa"));
  EXPECT_TRUE(labelMatches("sofa", "sofa"));
  EXPECT_FALSE(labelMatches("chair", "sofa"));
}

// A hand-built case: 2 views, 3 GT boxes; ranked detections TP (0.9), FP wrong label (0.8),
// TP (0.7), duplicate of a matched box = FP (0.6), FP no overlap (0.5). GT 3 → recall 2/3.
TEST(DetectionScore, KnownTruePositivesFalsePositivesAndAp) {
  auto gt = [](float x0, float y0, float x1, float y1, const char* label) {
    GroundTruthBox b;
    b.x0 = x0, b.y0 = y0, b.x1 = x1, b.y1 = y1, b.label = label;
    return b;
  };
  auto det = [](float x0, float y0, float x1, float y1, const char* label, float score) {
    Detection d;
    d.x0 = x0, d.y0 = y0, d.x1 = x1, d.y1 = y1, d.label = label, d.score = score;
    return d;
  };
  std::vector<ScoredView> v(2);
  v[0].gt = {gt(0, 0, 10, 10, "chair"), gt(20, 20, 30, 30, "sofa")};
  v[0].detections = {det(1, 1, 10, 10, "chair", 0.9f), det(20, 20, 30, 30, "bed", 0.8f), det(0, 0, 10, 9, "chair", 0.6f)};
  v[1].gt = {gt(5, 5, 15, 15, "bed")};
  v[1].detections = {det(5, 6, 15, 15, "bed", 0.7f), det(50, 50, 60, 60, "bed", 0.5f)};
  const DetectionScore s = scoreDetections(v, {0.5, 1.0}, {0.65, 0.4});
  EXPECT_EQ(s.gt_boxes, 3u);
  EXPECT_EQ(s.detections, 5u);
  // Precision at the two TPs: 1/1 (recall 1/3), 2/3 (recall 2/3): AP = 1/3 · 1 + 1/3 · 2/3.
  EXPECT_NEAR(s.ap50, 1.0 / 3 + 2.0 / 9, 1e-12);
  ASSERT_EQ(s.thresholds.size(), 2u);
  EXPECT_EQ(s.thresholds[0].true_positives, 2u);  // score ≥ 0.65: 0.9, 0.8, 0.7
  EXPECT_EQ(s.thresholds[0].false_positives, 1u);
  EXPECT_NEAR(s.thresholds[0].precision, 2.0 / 3, 1e-12);
  EXPECT_NEAR(s.thresholds[0].false_positives_per_view, 0.5, 1e-12);
  EXPECT_EQ(s.thresholds[1].false_positives, 3u);
  // ≤ 0.5 FP per view = 1 FP over 2 views: the ranking up to the 0.7 TP → recall 2/3.
  EXPECT_NEAR(s.recall_at_fp_per_view[0].second, 2.0 / 3, 1e-12);
  EXPECT_NEAR(s.recall_at_fp_per_view[1].second, 2.0 / 3, 1e-12);
  EXPECT_EQ(s.per_class.at("chair"), std::make_pair(std::size_t{1}, std::size_t{1}));
  EXPECT_EQ(s.per_class.at("sofa"), std::make_pair(std::size_t{0}, std::size_t{1}));
  EXPECT_EQ(s.per_class.at("bed"), std::make_pair(std::size_t{1}, std::size_t{1}));
  EXPECT_TRUE(std::isnan(scoreDetections({}).ap50));
}

// A property: on random views the score of the GT boxes themselves is perfect, and dropping
// each box with probability p leaves recall = the share kept (AP too: every kept box is a TP).
TEST(DetectionScore, GroundTruthAsDetectionsIsPerfectAndDropsLowerRecallExactly) {
  std::mt19937 rng(4);
  std::uniform_real_distribution<float> U(0.f, 200.f);
  std::vector<ScoredView> perfect, dropped;
  std::size_t kept = 0, total = 0;
  for (int v = 0; v < 20; ++v) {
    ScoredView a;
    for (int k = 0; k < 5; ++k) {
      GroundTruthBox g;
      g.x0 = U(rng), g.y0 = U(rng);
      g.x1 = g.x0 + 5 + U(rng) / 4, g.y1 = g.y0 + 5 + U(rng) / 4;
      g.label = k % 2 ? "chair" : "bed";
      a.gt.push_back(g);
      Detection d;
      d.x0 = g.x0, d.y0 = g.y0, d.x1 = g.x1, d.y1 = g.y1, d.label = g.label, d.score = 0.5f + U(rng) / 400;
      a.detections.push_back(d);
    }
    perfect.push_back(a);
    ScoredView b = a;
    b.detections.clear();
    for (const auto& d : a.detections)
      if (rng() % 3) b.detections.push_back(d);
    kept += b.detections.size();
    total += a.gt.size();
    dropped.push_back(b);
  }
  const auto p = scoreDetections(perfect);
  EXPECT_NEAR(p.ap50, 1.0, 1e-12);
  const auto d = scoreDetections(dropped);
  EXPECT_NEAR(d.ap50, static_cast<double>(kept) / total, 1e-12);
  EXPECT_NEAR(d.thresholds.front().recall, static_cast<double>(kept) / total, 1e-12);
  EXPECT_EQ(d.thresholds.front().false_positives, 0u);
}

TEST(Vocabulary, CocoNameableClasses) {
  EXPECT_TRUE(cocoNameable("chair"));
  EXPECT_TRUE(cocoNameable("sofa"));
  EXPECT_TRUE(cocoNameable("potted plant"));
  EXPECT_FALSE(cocoNameable("wardrobe"));
  EXPECT_FALSE(cocoNameable("kitchen cabinet"));
  EXPECT_FALSE(cocoNameable("box"));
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
  cfg.command =
      "while read -r line; do echo '{\"detections\": [{\"box\": [1, 2, 10, 12], \"label\": \"chair\", \"score\": 0.75}]}'; done";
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

// A process is gone when /proc has no entry for it or it is a zombie nobody reaped yet.
bool processAlive(int pid) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/stat");
  std::string stat;
  if (!std::getline(in, stat)) return false;
  const auto close_paren = stat.rfind(')');
  return close_paren == std::string::npos || close_paren + 2 >= stat.size() || stat[close_paren + 2] != 'Z';
}

int readPid(const std::string& path) {
  for (int i = 0; i < 400; ++i) {  // the command writes it right after starting
    std::ifstream in(path);
    int pid = 0;
    if (in >> pid && pid > 0) return pid;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return -1;
}

/// Runs `body` on another thread; fails (instead of hanging the suite) if it takes more than 30 s.
template <typename F>
void finishesWithin30s(F body, const std::string& what) {
  auto done = std::async(std::launch::async, body);
  if (done.wait_for(std::chrono::seconds(30)) != std::future_status::ready) {
    ADD_FAILURE() << what << " did not finish within 30 s";
    std::abort();  // the detector would hang the test process forever
  }
  done.get();
}

TEST(ExternalDetector, StopReachesTheWholeProcessGroupWhateverItIgnores) {
  test::TempDir dir;
  Frame f;
  f.rgb = ImageRgb8(32, 24, 3, 100);
  ExternalDetectorConfig cfg;
  cfg.image_dir = dir.str("img");
  cfg.timeout_s = 0.3;
  const std::string pid_file = dir.str("pid"), child_file = dir.str("child");
  struct Case {
    std::string name, command;
  };
  const std::vector<Case> cases = {
      {"hangs and ignores SIGTERM", "echo $$ > " + pid_file + "; trap '' TERM; while :; do sleep 0.05; done"},
      {"spawns a child that ignores SIGTERM", "(trap '' TERM; exec sleep 1000) & echo $! > " + child_file + "; echo $$ > " +
                                                  pid_file + "; while read -r l; do echo '{\"detections\": []}'; done"},
      {"closes stdout and stays", "echo $$ > " + pid_file + "; exec 1>&-; trap '' TERM; sleep 1000"},
  };
  for (const auto& c : cases) {
    SCOPED_TRACE(c.name);
    std::filesystem::remove(pid_file);
    std::filesystem::remove(child_file);
    cfg.command = c.command;
    int pid = -1, child = -1;
    finishesWithin30s(
        [&] {
          ExternalDetector d(cfg);
          d.detect(f, 0);
          pid = readPid(pid_file);
          if (std::filesystem::exists(child_file)) child = readPid(child_file);
          d.detect(f, 1);  // after a failure: restarted, fails again
        },
        c.name);
    ASSERT_GT(pid, 0);
    EXPECT_FALSE(processAlive(pid)) << "the command (pid " << pid << ") outlived the detector";
    if (child > 0) {
      EXPECT_FALSE(processAlive(child)) << "its child (pid " << child << ") outlived the detector";
    }
  }
}

TEST(ExternalDetector, StaleAndExtraReplyLinesAreSkipped) {
  test::TempDir dir;
  Frame f;
  f.rgb = ImageRgb8(32, 24, 3, 100);
  ExternalDetectorConfig cfg;
  cfg.image_dir = dir.str("img");
  cfg.timeout_s = 2.0;
  const std::string box = R"({"box": [1, 2, 10, 12], "label": "chair", "score": 0.9})";
  // A reply for the previous frame (with a box) before the right one (empty).
  cfg.command =
      "while read -r line; do f=$(echo \"$line\" | sed 's/.*\"frame\":\\([0-9]*\\).*/\\1/'); "
      "printf '{\"frame\": %d, \"detections\": [" +
      box +
      "]}\\n' $((f - 1)); "
      "printf '{\"frame\": %d, \"detections\": []}\\n' $f; done";
  {
    ExternalDetector d(cfg);
    for (int t = 1; t < 4; ++t) EXPECT_TRUE(d.detect(f, t).empty()) << t;
    const auto e = d.takeErrors();
    std::string all;
    for (const auto& x : e) all += x + "\n";
    ASSERT_EQ(e.size(), 3u) << all;
    EXPECT_NE(e[0].find("stale"), std::string::npos) << e[0];
  }
  // The older protocol (no frame) with an extra line after each reply: the extra line is dropped
  // before the next request instead of being read as its reply.
  cfg.command = "while read -r line; do echo '{\"detections\": []}'; echo '{\"detections\": [" + box + "]}'; done";
  {
    ExternalDetector d(cfg);
    for (int t = 0; t < 3; ++t) {
      EXPECT_TRUE(d.detect(f, t).empty()) << t;
      std::this_thread::sleep_for(std::chrono::milliseconds(200));  // the extra line arrives
    }
    const auto e = d.takeErrors();
    EXPECT_GE(e.size(), 2u);
  }
  // Scores are confidences: 7 or 1e308 would become the object's weight. Dropped, and logged.
  cfg.command =
      "while read -r line; do echo '{\"detections\": [{\"box\": [1, 2, 10, 12], \"label\": \"chair\", \"score\": 7}, "
      "{\"box\": [1, 2, 10, 12], \"label\": \"bed\", \"score\": 1e308}, {\"box\": [1, 2, 10, 12], \"label\": \"tv\", "
      "\"score\": 0.6}]}'; done";
  {
    ExternalDetector d(cfg);
    const auto r = d.detect(f, 0);
    ASSERT_EQ(r.size(), 1u);
    EXPECT_EQ(r[0].label, "tv");
    EXPECT_EQ(d.takeErrors().size(), 2u);
  }
}

// Protocol 2: a reply's masks, as run lengths or an id PNG (8 or 16 bit), become the frame's
// pixel masks; a mask alone gives its bounds as the box; the errors name what is wrong.
TEST(ExternalDetector, MasksAsRunLengthsOrIdImagesAndTheirErrors) {
  test::TempDir dir;
  const int w = 7, h = 5;
  std::mt19937 rng(3);
  for (int t = 0; t < 50; ++t) {
    std::vector<std::uint8_t> want(w * h);
    for (auto& v : want) v = rng() % 3 == 0;
    want[static_cast<std::size_t>(rng() % want.size())] = 1;  // never empty
    // Run lengths written out by hand: alternate from "outside".
    std::string runs;
    std::uint8_t cur = 0;
    int len = 0;
    for (const std::uint8_t v : want) {
      if (v != cur) {
        runs += (runs.empty() ? "" : ",") + std::to_string(len);
        cur = v, len = 0;
      }
      ++len;
    }
    runs += (runs.empty() ? "" : ",") + std::to_string(len);
    const auto r = parseDetectorReply(R"({"detections": [{"label": "x", "score": 0.5, "mask": {"rle": [)" + runs + "]}}]}", 0.1,
                                      nullptr, w, h);
    ASSERT_EQ(r.size(), 1u);
    ASSERT_EQ(r[0].mask, want) << runs;
    EXPECT_EQ(r[0].mask_width, w);
    int x0 = w, y0 = h, x1 = -1, y1 = -1;
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x)
        if (want[y * w + x]) x0 = std::min(x0, x), x1 = std::max(x1, x), y0 = std::min(y0, y), y1 = std::max(y1, y);
    EXPECT_EQ(r[0].x0, x0);
    EXPECT_EQ(r[0].y0, y0);
    EXPECT_EQ(r[0].x1, x1 + 1);
    EXPECT_EQ(r[0].y1, y1 + 1);
  }
  // An id image: 16 bit with ids up to 300, and the same ids (mod 256) as 8 bit.
  Image<std::uint16_t> ids(w, h, 1, 0);
  Image<std::uint8_t> ids8(w, h, 1, 0);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      ids.at(x, y) = static_cast<std::uint16_t>(x < 3 ? 300 : (y < 2 ? 7 : 0)), ids8.at(x, y) = ids.at(x, y) % 256;
  writePng16(dir.str("ids16.png"), ids);
  writePng8(dir.str("ids8.png"), ids8);
  const auto r16 =
      parseDetectorReply(R"({"detections": [{"label": "a", "score": 0.5, "mask": {"png": ")" + dir.str("ids16.png") +
                             R"(", "id": 300}}, {"box": [0, 0, 7, 5], "label": "b", "score": 0.5, "mask": {"png": ")" +
                             dir.str("ids16.png") + R"(", "id": 7}}]})",
                         0.1, nullptr, w, h);
  ASSERT_EQ(r16.size(), 2u);
  EXPECT_EQ(r16[0].x0, 0);
  EXPECT_EQ(r16[0].x1, 3);
  EXPECT_EQ(r16[0].y1, 5);
  EXPECT_EQ(r16[1].x0, 0);  // the box given beside the mask is kept as given
  EXPECT_EQ(r16[1].x1, 7);
  const auto r8 = parseDetectorReply(
      R"({"detections": [{"label": "b", "score": 0.5, "mask": {"png": ")" + dir.str("ids8.png") + R"(", "id": 7}}]})", 0.1,
      nullptr, w, h);
  ASSERT_EQ(r8.size(), 1u);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      EXPECT_EQ(r16[0].mask[y * w + x], ids.at(x, y) == 300);
      EXPECT_EQ(r16[1].mask[y * w + x], ids.at(x, y) == 7);
      EXPECT_EQ(r8[0].mask[y * w + x], ids.at(x, y) == 7);
    }
  // Box-only replies need no frame size.
  EXPECT_EQ(parseDetectorReply(R"({"detections": [{"box": [1, 2, 3, 4], "label": "a", "score": 0.5}]})", 0.1).size(), 1u);
  const auto refused = [](const std::string& mask, const std::string& says, int fw, int fh) {
    try {
      parseDetectorReply(R"({"detections": [{"label": "a", "score": 0.5, "mask": )" + mask + "}]}", 0.1, nullptr, fw, fh);
      ADD_FAILURE() << mask << " was accepted";
    } catch (const FormatError& e) {
      EXPECT_NE(std::string(e.what()).find(says), std::string::npos) << e.what();
    }
  };
  refused(R"({"rle": [3, 40]})", "more than the 35 pixels", w, h);
  refused(R"({"rle": [3, 4]})", "cover 7 of the 35", w, h);
  refused(R"({"rle": [3, -4, 100]})", "is not a count", w, h);
  refused(R"({"rle": [35]})", "empty mask", w, h);
  refused(R"({"png": ")" + dir.str("ids16.png") + R"(", "id": 300})", "ids16.png is 7x5, the frame 8x5", 8, 5);
  refused(R"({"png": ")" + dir.str("missing.png") + R"("})", "missing.png", w, h);
  refused(R"({"rle": [35]})", "no frame size", 0, 0);
  refused(R"("a.png")", "not an object", w, h);
}

// Protocol 2 requests carry the depth (16-bit millimetres), the intrinsics and the pose; a client
// answering with a run-length mask gets it back at the frame's pixels.
TEST(ExternalDetector, RequestsCarryDepthIntrinsicsAndPose) {
  test::TempDir dir;
  Frame f;
  f.camera = PinholeCamera{8, 6, 10.f, 11.f, 3.5f, 2.5f};
  f.rgb = ImageRgb8(8, 6, 3, 100);
  f.depth = DepthImage(8, 6, 1, 0.f);
  for (int y = 0; y < 6; ++y)
    for (int x = 0; x < 8; ++x) f.depth.at(x, y) = x == 0 ? 0.f : 0.5f + 0.25f * static_cast<float>(x + y);
  f.T_W_C = Pose::Identity();
  f.T_W_C.translation() = Vec3f(1, 2, 3);
  ExternalDetectorConfig cfg;
  cfg.image_dir = dir.str("img");
  cfg.timeout_s = 5.0;
  cfg.command = "while read -r line; do printf '%s\\n' \"$line\" > " + dir.str("request.json") +
                "; echo '{\"detections\": [{\"label\": \"a\", \"score\": 0.9, \"mask\": {\"rle\": [9, 2, 37]}}]}'; done";
  ExternalDetector d(cfg);
  const auto r = d.detect(f, 4);
  ASSERT_EQ(r.size(), 1u) << (d.takeErrors().empty() ? "" : d.takeErrors()[0]);
  EXPECT_EQ(r[0].mask_width, 8);
  EXPECT_EQ(r[0].mask_height, 6);
  EXPECT_EQ(r[0].x0, 1);
  EXPECT_EQ(r[0].x1, 3);
  EXPECT_EQ(r[0].y0, 1);
  EXPECT_EQ(r[0].y1, 2);
  const auto req = nlohmann::json::parse(test::slurp(dir.str("request.json")));
  EXPECT_EQ(req["protocol"], 2);
  EXPECT_EQ(req["frame"], 4);
  EXPECT_EQ(req["depth_scale"], 1000);
  EXPECT_FLOAT_EQ(req["intrinsics"]["fx"].get<float>(), 10.f);
  EXPECT_FLOAT_EQ(req["intrinsics"]["cy"].get<float>(), 2.5f);
  EXPECT_EQ(req["T_W_C"][1][3], 2.0);
  EXPECT_EQ(req["T_W_C"][3][3], 1.0);
  const auto mm = readPng16(req["depth"].get<std::string>());
  ASSERT_EQ(mm.width(), 8);
  for (int y = 0; y < 6; ++y)
    for (int x = 0; x < 8; ++x) EXPECT_EQ(mm.at(x, y), x == 0 ? 0 : static_cast<int>(std::lround(1000.0 * f.depth.at(x, y))));
}

// With a mask the cluster is exactly the mask's pixels that have depth, unprojected in row-major
// order (no central median, no band), for random masks on a frame with holes.
TEST(ObjectMemory, AMaskLiftsExactlyItsValidDepthPixels) {
  std::mt19937 rng(21);
  const Frame f = boxRoomFrameWithHoles(rng, 5);
  ObjectMemoryConfig cfg;
  cfg.min_valid_pixels = 5;
  const ObjectMemory mem(cfg);
  const int w = f.depth.width(), h = f.depth.height();
  for (int t = 0; t < 40; ++t) {
    Detection d;
    d.mask.assign(static_cast<std::size_t>(w) * h, 0);
    d.mask_width = w, d.mask_height = h;
    const int cx = static_cast<int>(rng() % w), cy = static_cast<int>(rng() % h), r = 3 + static_cast<int>(rng() % 30);
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) d.mask[y * w + x] = (x - cx) * (x - cx) + (y - cy) * (y - cy) <= r * r && rng() % 4;
    d.x0 = 0, d.y0 = 0, d.x1 = static_cast<float>(w), d.y1 = static_cast<float>(h);
    std::vector<Vec3d> want;
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x)
        if (d.mask[y * w + x] && f.depth.at(x, y) > 0)
          want.push_back((f.T_W_C * f.camera.unproject(Vec2f(static_cast<float>(x), static_cast<float>(y)), f.depth.at(x, y)))
                             .cast<double>());
    const auto got = mem.clusterOf(d, f);
    ASSERT_EQ(got.valid, want.size()) << t;
    if (static_cast<int>(want.size()) < cfg.min_valid_pixels) {
      EXPECT_TRUE(got.cluster_W.empty());
      continue;
    }
    ASSERT_EQ(got.cluster_W, want) << t;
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
    if (!p[0].normals_W[k].isZero()) {
      EXPECT_NEAR(p[0].normals_W[k].dot((c - e.centroid_W).normalized()), 1.0, 1e-12);
    }
  }
  // Known voxels are not proxies; the centroid's own voxel has no outward direction.
  g.set(g.voxelAt(Vec3d(1.4, 1.5, 1.5)), VoxelState::kFree);
  g.set(g.voxelAt(Vec3d(1.6, 1.5, 1.5)), VoxelState::kOccupied);
  p = extractProxies(mem, g, cfg);
  EXPECT_EQ(p[0].voxels.size(), 8u * 16u * 8u - 2u);
  int zero = 0;
  for (const auto& n : p[0].normals_W) zero += n.isZero();
  EXPECT_EQ(zero, 1);
  // Random labels (rows of every length of UNK runs, the vector lanes' tails): the voxels are the
  // box's UNK voxels in z, y, x order, each with its centre and direction.
  std::mt19937 rng(9);
  for (int z = 0; z < g.dims().z(); ++z)
    for (int y = 0; y < g.dims().y(); ++y)
      for (int x = 0; x < g.dims().x(); ++x)
        if (rng() % 3 == 0) g.set({x, y, z}, rng() % 2 ? VoxelState::kFree : VoxelState::kOccupied);
  e.centroid_W = Vec3d(1.4321, 1.5678, 1.5123);
  mem.setObjects({e});
  p = extractProxies(mem, g, cfg);
  std::vector<VoxelIndex> expect;
  for (int z = 0; z < g.dims().z(); ++z)
    for (int y = 0; y < g.dims().y(); ++y)
      for (int x = 0; x < g.dims().x(); ++x) {
        const Vec3d c = g.center({x, y, z});
        if ((c - e.centroid_W).cwiseAbs().maxCoeff() > 0.4 + 1e-9) continue;
        const Vec3d h(0.2, 0.4, 0.2);
        if (((c - e.centroid_W).cwiseAbs() - h).maxCoeff() <= 0 && g.state({x, y, z}) == VoxelState::kUnknown)
          expect.push_back({x, y, z});
      }
  ASSERT_EQ(p[0].voxels, expect);
  for (std::size_t k = 0; k < expect.size(); ++k) {
    EXPECT_EQ(p[0].centers_W[k], g.center(expect[k]));
    if (expect[k] == g.voxelAt(e.centroid_W)) {
      EXPECT_TRUE(p[0].normals_W[k].isZero());
      continue;
    }
    const Vec3d n = (g.center(expect[k]) - e.centroid_W).normalized();
    EXPECT_LT((p[0].normals_W[k] - n).norm(), 1e-15) << k;
  }
}

TEST(ObjectMemory, PercentilesEqualReadingASortedCopy) {
  // The selections must give exactly the values of the sorted-copy definition, ties and tiny
  // sizes included.
  std::mt19937 rng(3);
  auto sorted = [](std::vector<double> v, double q) {
    std::sort(v.begin(), v.end());
    const double pos = q * static_cast<double>(v.size() - 1);
    const auto i = static_cast<std::size_t>(std::floor(pos));
    const std::size_t j = std::min(i + 1, v.size() - 1);
    return v[i] + (pos - static_cast<double>(i)) * (v[j] - v[i]);
  };
  for (int t = 0; t < 3000; ++t) {
    // Small sizes (selections), large ones (the histogram: clusters of equal values, values
    // crossing zero, one far outlier that leaves nearly everything in one bin).
    const std::size_t n = 1 + rng() % (t % 10 == 0 ? 30000 : t % 3 == 0 ? 2000 : 30);
    std::vector<double> v(n);
    const int kind = t % 4;
    for (auto& x : v) {
      x = rng() % 4 == 0 ? static_cast<double>(rng() % 5) : std::ldexp(static_cast<double>(rng()), -20);
      if (kind == 1) x = static_cast<float>(std::ldexp(static_cast<double>(rng()), -31) - 1.0);
      if (kind == 2) x = 2.0 + std::ldexp(static_cast<double>(rng() % 7), -40);
    }
    if (kind == 3) v[rng() % n] = 1e9;
    const std::array<double, 3> qs{0.05 * static_cast<double>(t % 5), 0.5, 0.9 + 0.02 * static_cast<double>(t % 6)};
    std::vector<double> w = v;
    const auto p = percentiles3(w, qs);
    for (int k = 0; k < 3; ++k)
      ASSERT_EQ(p[static_cast<std::size_t>(k)], sorted(v, qs[static_cast<std::size_t>(k)])) << t << " " << k;
    // The float version (the memory's points are float) equals the definition on the same values.
    std::vector<float> vf(v.begin(), v.end());
    const std::vector<double> vd(vf.begin(), vf.end());
    const auto pf = percentiles3(vf, qs);
    for (int k = 0; k < 3; ++k)
      ASSERT_EQ(pf[static_cast<std::size_t>(k)], sorted(vd, qs[static_cast<std::size_t>(k)])) << t << " " << k;
  }
}

TEST(Proxies, ExtractorAcrossStepsEqualsAFreshExtraction) {
  // Planning steps: voxels become known, objects move, merge (grow), appear and disappear, one
  // known voxel is set back to UNK (never done by the integrators; the extractor must notice), and
  // the grid is replaced by one of another geometry. Every call equals extractProxies exactly.
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> U(0.3, 2.7), R(0.05, 0.6);
  auto randomObject = [&] {
    ObjectEntry e;
    e.centroid_W = Vec3d(U(rng), U(rng), U(rng));
    const Vec3d r(R(rng), R(rng), R(rng));
    e.extent_min_W = e.centroid_W - r / 2;
    e.extent_max_W = e.centroid_W + r / 2;
    e.weight = 0.3 + 0.1 * static_cast<double>(rng() % 7);
    return e;
  };
  std::vector<ObjectEntry> objects;
  for (int j = 0; j < 5; ++j) objects.push_back(randomObject());
  OccupancyGrid g(Aabb{Vec3f::Zero(), Vec3f(3.f, 3.f, 3.f)}, OccupancyGridConfig{});
  ProxyExtractor extractor;
  ProxyConfig cfg;
  long reused_voxels = 0;
  int same = 0;  // proxies reported equal to one of the call before (previousIndex)
  std::vector<ObjectProxy> before;
  for (int step = 0; step < 40; ++step) {
    if (step == 25) g = OccupancyGrid(Aabb{Vec3f(-0.1f, 0.f, 0.f), Vec3f(3.2f, 3.f, 2.9f)}, OccupancyGridConfig{});
    for (int k = 0; k < (step % 4 == 1 ? 0 : 3000); ++k) {  // observations (none at some steps)
      const VoxelIndex v{static_cast<int>(rng() % static_cast<unsigned>(g.dims().x())),
                         static_cast<int>(rng() % static_cast<unsigned>(g.dims().y())),
                         static_cast<int>(rng() % static_cast<unsigned>(g.dims().z()))};
      if (g.state(v) == VoxelState::kUnknown) g.set(v, rng() % 4 ? VoxelState::kFree : VoxelState::kOccupied);
    }
    if (step % 7 == 3) objects[rng() % objects.size()].extent_max_W += Vec3d(0.1, 0.05, 0.0);  // a merge grows it
    if (step % 9 == 4) objects[rng() % objects.size()].centroid_W.x() += 0.07;
    if (step % 11 == 5) objects.push_back(randomObject());
    if (step % 13 == 6 && objects.size() > 2) objects.erase(objects.begin() + 1);
    if (step % 5 == 2) objects[rng() % objects.size()].weight += 0.05;  // weight alone keeps the voxels
    if (step == 17) {                                                   // one known voxel inside object 0's box back to UNK
      const VoxelIndex v = g.voxelAt(objects[0].centroid_W);
      bool done = false;
      for (int z = std::max(0, v.z - 2); z <= std::min(g.dims().z() - 1, v.z + 2) && !done; ++z)
        for (int y = std::max(0, v.y - 2); y <= std::min(g.dims().y() - 1, v.y + 2) && !done; ++y) {
          if (g.state({v.x, y, z}) == VoxelState::kUnknown) continue;
          g.set({v.x, y, z}, VoxelState::kUnknown);
          done = true;
        }
      ASSERT_TRUE(done);
    }
    ObjectMemory mem;
    mem.setObjects(objects);
    const auto expect = extractProxies(mem, g, cfg);
    const auto& got = extractor.extract(mem, g, cfg);
    ASSERT_EQ(got.size(), expect.size()) << step;
    for (std::size_t j = 0; j < got.size(); ++j) {
      EXPECT_EQ(got[j].object, expect[j].object) << step;
      EXPECT_EQ(got[j].weight, expect[j].weight) << step;
      ASSERT_EQ(got[j].voxels, expect[j].voxels) << "step " << step << " object " << j;
      ASSERT_EQ(got[j].centers_W, expect[j].centers_W) << step;
      ASSERT_EQ(got[j].normals_W, expect[j].normals_W) << step;
      reused_voxels += static_cast<long>(got[j].voxels.size());
    }
    // previousIndex: an equal proxy of the call before, or −1.
    ASSERT_EQ(extractor.previousIndex().size(), got.size());
    for (std::size_t j = 0; j < got.size(); ++j) {
      const std::int64_t i = extractor.previousIndex()[j];
      if (i < 0) continue;
      ASSERT_LT(static_cast<std::size_t>(i), before.size()) << step;
      const ObjectProxy& b = before[static_cast<std::size_t>(i)];
      ASSERT_EQ(got[j].voxels, b.voxels) << "step " << step << " object " << j;
      ASSERT_EQ(got[j].centers_W, b.centers_W) << step;
      ASSERT_EQ(got[j].normals_W, b.normals_W) << step;
      ++same;
    }
    before = got;
  }
  EXPECT_GT(reused_voxels, 0);
  EXPECT_GT(same, 10) << "previousIndex never exercised";
}

}  // namespace
}  // namespace occamview
