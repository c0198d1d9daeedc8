// The model-free sources: the segments detector on rendered box rooms (exact boxes, no object
// in a room of walls only, structure planes recovered), the union detector, confirmation across
// views in the object memory on scripted detection sequences, and class-agnostic scoring.

#include <gtest/gtest.h>

#include <cmath>

#include "occamview/core/error.h"
#include "occamview/objects/detection_score.h"
#include "occamview/objects/detector_registry.h"
#include "occamview/objects/object_memory.h"
#include "occamview/objects/segments_detector.h"
#include "occamview/scene/primitives.h"
#include "occamview/sim/simulator.h"

namespace occamview {
namespace {

// The pixel bounds of instance id in the frame ([x0, x1) × [y0, y1)), or an empty box.
Detection pixelBox(const Frame& f, int id) {
  int x0 = 1 << 30, y0 = 1 << 30, x1 = -1, y1 = -1;
  for (int y = 0; y < f.instance.height(); ++y)
    for (int x = 0; x < f.instance.width(); ++x)
      if (f.instance.at(x, y) == id) {
        x0 = std::min(x0, x);
        x1 = std::max(x1, x);
        y0 = std::min(y0, y);
        y1 = std::max(y1, y);
      }
  Detection d;
  if (x1 < 0) return d;
  d.x0 = static_cast<float>(x0);
  d.y0 = static_cast<float>(y0);
  d.x1 = static_cast<float>(x1 + 1);
  d.y1 = static_cast<float>(y1 + 1);
  return d;
}

TEST(SegmentsDetector, TheCubeOnTheFloorIsExactlyItsPixelBox) {
  const Scene s = makeBoxRoom();
  const Simulator sim(s);
  SegmentsDetector det;
  // Views of the 0.5 m cube at (2.5..3, 1..1.5) from several places and heights.
  // (Not at a grazing angle to its top: rows whose depth jumps more than connect_distance apart.)
  const std::vector<Pose> poses = {lookAt(Vec3f(1.0f, 1.25f, 1.0f), Vec3f(1, 0, -0.35f).normalized()),
                                   lookAt(Vec3f(1.2f, 2.6f, 1.4f), Vec3f(1.2f, -1, -0.8f).normalized()),
                                   lookAt(Vec3f(3.7f, 2.7f, 1.0f), Vec3f(-0.6f, -1, -0.5f).normalized())};
  for (std::size_t k = 0; k < poses.size(); ++k) {
    const Frame f = sim.render(poses[k]);
    const SegmentsResult r = det.segment(f);
    ASSERT_EQ(r.detections.size(), 1u) << "view " << k;
    const Detection want = pixelBox(f, 6);
    const Detection& got = r.detections[0];
    EXPECT_EQ(got.label, "object");
    EXPECT_EQ(got.instance, -1);
    // Exact, but along the edge where the cube stands on the floor: those pixels' normals mix the
    // floor's and the face's (a concave edge, like a room corner) and they lie within the floor's
    // distance tolerance, so a pixel on either side of that edge may go either way.
    const auto atContact = [&](int x, int y) {
      const int me = f.instance.at(x, y);
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          const int u = x + dx, w = y + dy;
          if (u < 0 || w < 0 || u >= f.instance.width() || w >= f.instance.height()) continue;
          const int other = f.instance.at(u, w);
          if ((me == 6 && other == 0) || (me == 0 && other == 6)) return true;
        }
      return false;
    };
    EXPECT_NEAR(got.x0, want.x0, 1) << "view " << k;
    EXPECT_EQ(got.y0, want.y0) << "view " << k;
    EXPECT_NEAR(got.x1, want.x1, 1) << "view " << k;
    EXPECT_NEAR(got.y1, want.y1, 1) << "view " << k;
    EXPECT_GT(got.score, 0.25f);
    EXPECT_LE(got.score, 1.0f);
    // The segment's pixels are the cube's (every other pixel is structure).
    int moved = 0;
    for (int y = 0; y < f.instance.height(); ++y)
      for (int x = 0; x < f.instance.width(); ++x) {
        const std::int32_t l = r.label[static_cast<std::size_t>(y * f.instance.width() + x)];
        const bool cube = f.instance.at(x, y) == 6;
        if ((l == 0) != cube && atContact(x, y)) {
          ++moved;
          continue;
        }
        EXPECT_EQ(l == 0, cube) << "view " << k << " pixel " << x << "," << y;
        if (l != 0) {
          EXPECT_EQ(l, -2) << "view " << k << " pixel " << x << "," << y;
        }
      }
    EXPECT_LE(moved, 2 * static_cast<int>(want.x1 - want.x0)) << "view " << k;
    // detect() is segment() above η_det, and the same frame gives the same boxes.
    const auto again = det.detect(f, 3);
    ASSERT_EQ(again.size(), 1u);
    EXPECT_EQ(again[0].x0, got.x0);
    EXPECT_EQ(again[0].score, got.score);
  }
}

TEST(SegmentsDetector, FloorAndWallsAreRecoveredPlanesAndGiveNoObject) {
  BoxRoomConfig rc;
  rc.with_object = false;
  const Scene s = makeBoxRoom(rc);
  const Simulator sim(s);
  SegmentsDetector det;
  const std::vector<Pose> poses = {lookAt(Vec3f(1.0f, 1.5f, 1.5f), Vec3f(-1, 0, 0)),
                                   lookAt(Vec3f(2.0f, 1.5f, 1.2f), Vec3f(1, 1, -0.4f).normalized()),
                                   lookAt(Vec3f(0.5f, 0.5f, 2.0f), Vec3f(1, 1, -1.0f).normalized()),
                                   lookAt(Vec3f(3.5f, 2.5f, 0.3f), Vec3f(-1, -0.7f, 0.6f).normalized())};
  for (std::size_t k = 0; k < poses.size(); ++k) {
    const Frame f = sim.render(poses[k]);
    const SegmentsResult r = det.segment(f);
    std::string planes;
    for (const auto& p : r.planes)
      planes += " (" + std::to_string(p.normal_W.x()) + " " + std::to_string(p.normal_W.y()) + " " +
                std::to_string(p.normal_W.z()) + " | " + std::to_string(p.offset) + ", " + std::to_string(p.pixels) + " px, " +
                std::to_string(p.beyond) + " beyond, " + (p.structure ? "structure)" : "not)");
    for (const auto& d : r.detections)
      planes +=
          " box " + std::to_string(d.x0) + " " + std::to_string(d.y0) + " " + std::to_string(d.x1) + " " + std::to_string(d.y1);
    EXPECT_TRUE(r.detections.empty()) << "view " << k << ": " << r.detections.size() << " boxes in an empty room;" << planes;
    ASSERT_FALSE(r.planes.empty());
    for (const auto& p : r.planes) {
      if (!p.structure) continue;
      // Each structure plane is one of the room's six: an axis normal and offset 0 or −size.
      const Vec3f a = p.normal_W.cwiseAbs();
      const int axis = a.x() > 0.99f ? 0 : a.y() > 0.99f ? 1 : 2;
      EXPECT_GT(a[axis], 0.9999f) << "view " << k;
      const float at = -p.offset / p.normal_W[axis];  // the plane's coordinate on its axis
      const float size = rc.size_m[axis];
      EXPECT_TRUE(std::abs(at) < 1e-3f || std::abs(at - size) < 1e-3f) << "view " << k << " axis " << axis << " at " << at;
    }
  }
}

TEST(SegmentsDetector, TruncationAndMissingDepthLowerTheScore) {
  const Scene s = makeBoxRoom();
  const Simulator sim(s);
  SegmentsDetector det;
  const Frame whole = sim.render(lookAt(Vec3f(1.0f, 1.25f, 0.6f), Vec3f(1, 0, -0.1f).normalized()));
  const float full = det.segment(whole).detections.at(0).score;
  // Turned so that the cube leaves the image on the right: cut by the border.
  const Frame cut = sim.render(lookAt(Vec3f(1.0f, 1.25f, 0.6f), Vec3f(1, 0.8f, -0.1f).normalized()));
  const auto rc = det.segment(cut);
  ASSERT_EQ(rc.detections.size(), 1u);
  EXPECT_EQ(rc.detections[0].x1, static_cast<float>(cut.camera.width));
  EXPECT_LT(rc.detections[0].score, full);
  // A band of missing depth through the cube: still one object (the parts join in 3D), lower score.
  Frame holed = whole;
  const Detection b = pixelBox(whole, 6);
  const int mid = static_cast<int>((b.y0 + b.y1) / 2);
  for (int y = mid - 1; y <= mid + 1; ++y)
    for (int x = 0; x < holed.depth.width(); ++x) holed.depth.at(x, y) = 0.f;
  const auto rh = det.segment(holed);
  ASSERT_EQ(rh.detections.size(), 1u);
  EXPECT_LT(rh.detections[0].score, full);
}

// Colour takes part only as far as asked: at the loosest setting it changes nothing against depth
// alone, and the default (15 a channel) keeps the cube whole; where the cube's faces meet, their
// shading differs (the head light), so a strict colour rule on both the pixel connections and the
// merge keeps its faces apart, while the merge alone joins them again.
TEST(SegmentsDetector, ColourSplitsWhatDepthJoinsOnlyWhenAsked) {
  const Scene s = makeBoxRoom();
  const Simulator sim(s);
  const Frame f = sim.render(lookAt(Vec3f(1.2f, 2.6f, 1.4f), Vec3f(1.2f, -1, -0.8f).normalized()));
  const auto boxesOf = [&](const SegmentsConfig& c) { return SegmentsDetector(c).segment(f).detections; };
  SegmentsConfig depth_only;
  depth_only.connect_color = 0;
  const std::vector<Detection> plain = boxesOf(depth_only);
  ASSERT_EQ(plain.size(), 1u);
  const std::vector<Detection> by_default = boxesOf({});
  ASSERT_EQ(by_default.size(), 1u);
  EXPECT_EQ(by_default[0].x0, plain[0].x0);
  EXPECT_EQ(by_default[0].x1, plain[0].x1);
  EXPECT_EQ(by_default[0].y0, plain[0].y0);
  EXPECT_EQ(by_default[0].y1, plain[0].y1);
  SegmentsConfig loose;
  loose.connect_color = 255;
  loose.merge_color = 255;
  const std::vector<Detection> same = boxesOf(loose);
  ASSERT_EQ(same.size(), 1u);
  EXPECT_EQ(same[0].x0, plain[0].x0);
  EXPECT_EQ(same[0].y1, plain[0].y1);
  EXPECT_EQ(same[0].score, plain[0].score);
  SegmentsConfig split;
  split.connect_color = 1;
  split.min_pixels = 20;
  const std::vector<Detection> rejoined = boxesOf(split);
  ASSERT_EQ(rejoined.size(), 1u) << "the faces touch in 3D: the merge joins them";
  EXPECT_EQ(rejoined[0].x0, plain[0].x0);
  EXPECT_EQ(rejoined[0].x1, plain[0].x1);
  split.merge_color = 1;
  EXPECT_GE(boxesOf(split).size(), 2u) << "faces of different shading stay apart";
  split.connect_color = 300;
  EXPECT_THROW(SegmentsDetector{split}, ConfigError);
}

TEST(SegmentsDetector, SettingsAreCheckedByName) {
  SegmentsConfig c;
  c.max_size_m = 0.05;  // below min_size_m
  try {
    SegmentsDetector d(c);
    FAIL() << "accepted max_size_m below min_size_m";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("detector.segments.max_size_m"), std::string::npos) << e.what();
  }
  c = {};
  c.sample_step = 0;
  EXPECT_THROW(SegmentsDetector{c}, ConfigError);
}

TEST(UnionDetector, ReturnsEveryPartsBoxesAndChecksItsParts) {
  const Scene s = makeBoxRoom();
  const Simulator sim(s);
  DetectorSetup setup;
  for (const auto& o : s.objects) {
    setup.classes.push_back(o.class_name);
    setup.structural.push_back(o.structural);
  }
  setup.parts = {"oracle", "segments"};
  auto u = detectorRegistry().create("union", setup);
  EXPECT_EQ(u->name(), "union(oracle+segments)");
  const Frame f = sim.render(lookAt(Vec3f(1.0f, 1.25f, 0.6f), Vec3f(1, 0, -0.1f).normalized()));
  const auto d = u->detect(f, 0);
  ASSERT_EQ(d.size(), 2u);
  EXPECT_EQ(d[0].label, "box");
  EXPECT_EQ(d[1].label, "object");
  EXPECT_EQ(d[0].x0, d[1].x0);  // one cube, the same box from both
  setup.parts = {"segments"};
  EXPECT_THROW(detectorRegistry().validate("union", setup), ConfigError);
  setup.parts = {"segments", "union"};
  EXPECT_THROW(detectorRegistry().validate("union", setup), ConfigError);
  setup.parts = {"segments", "no-such-detector"};
  EXPECT_THROW(detectorRegistry().validate("union", setup), ConfigError);
}

// The cube seen from two places, one detection (its pixel box) in each.
struct TwoViews {
  Scene scene = makeBoxRoom();
  Simulator sim{scene};
  Frame f1 = sim.render(lookAt(Vec3f(1.0f, 1.25f, 0.6f), Vec3f(1, 0, -0.1f).normalized()));
  Frame f2 = sim.render(lookAt(Vec3f(2.75f, 2.6f, 0.9f), Vec3f(0, -1, -0.3f).normalized()));
  Detection at(const Frame& f, float score, const std::string& label = "box") const {
    Detection d = pixelBox(f, 6);
    d.score = score;
    d.label = label;
    return d;
  }
};

TEST(Confirmation, LowScoresWaitForViewsThatAgree) {
  const TwoViews v;
  ObjectMemoryConfig c;
  c.confirm_views = 2;
  c.confirm_floor = 0.05;
  c.detection_threshold = 0.5;
  ObjectMemory mem(c);
  // Below the floor: nothing, not even tentative.
  EXPECT_EQ(mem.update({v.at(v.f1, 0.04f)}, v.f1), 0);
  EXPECT_TRUE(mem.tentative().empty());
  // One view at 0.3: tentative only; the same view twice is still one view.
  EXPECT_EQ(mem.update({v.at(v.f1, 0.3f), v.at(v.f1, 0.2f)}, v.f1), 2);
  EXPECT_TRUE(mem.objects().empty());
  ASSERT_EQ(mem.tentative().size(), 1u);
  EXPECT_NEAR(mem.tentative()[0].weight, 0.3, 1e-6);  // the best of the view
  // A second view agrees on the place: an object, weight 1 − (1 − 0.3)(1 − 0.3).
  mem.update({v.at(v.f2, 0.3f)}, v.f2);
  ASSERT_EQ(mem.objects().size(), 1u);
  EXPECT_TRUE(mem.tentative().empty());
  EXPECT_NEAR(mem.objects()[0].weight, 1.0 - 0.7 * 0.7, 1e-6);
  EXPECT_EQ(mem.objects()[0].observations, 3);
  // A later low score adds to the object and keeps its weight.
  mem.update({v.at(v.f1, 0.1f)}, v.f1);
  ASSERT_EQ(mem.objects().size(), 1u);
  EXPECT_NEAR(mem.objects()[0].weight, 0.51, 1e-6);
  EXPECT_EQ(mem.objects()[0].observations, 4);
  // At or above η_det: an object at once, as without confirmation.
  ObjectMemory direct(c);
  direct.update({v.at(v.f1, 0.5f)}, v.f1);
  EXPECT_EQ(direct.objects().size(), 1u);
  // Three views needed: two do not confirm.
  c.confirm_views = 3;
  ObjectMemory three(c);
  three.update({v.at(v.f1, 0.3f)}, v.f1);
  three.update({v.at(v.f2, 0.3f)}, v.f2);
  EXPECT_TRUE(three.objects().empty());
  three.update({v.at(v.f1, 0.3f)}, v.f1);
  ASSERT_EQ(three.objects().size(), 1u);
  EXPECT_NEAR(three.objects()[0].weight, 1.0 - 0.7 * 0.7 * 0.7, 1e-6);
}

TEST(Confirmation, OffByDefaultEveryDetectionIsAnObject) {
  const TwoViews v;
  ObjectMemory mem;                      // confirm_views 0
  mem.update({v.at(v.f1, 0.1f)}, v.f1);  // the detector's threshold filtered before; the memory takes all
  ASSERT_EQ(mem.objects().size(), 1u);
  EXPECT_TRUE(mem.tentative().empty());
}

TEST(Confirmation, AssociationByPlaceIgnoresLabelFlicker) {
  const TwoViews v;
  ObjectMemoryConfig c;
  ObjectMemory by_label(c);
  by_label.update({v.at(v.f1, 0.6f, "chair")}, v.f1);
  by_label.update({v.at(v.f2, 0.7f, "sofa")}, v.f2);
  EXPECT_EQ(by_label.objects().size(), 2u);
  c.associate = "any";
  ObjectMemory by_place(c);
  by_place.update({v.at(v.f1, 0.6f, "chair")}, v.f1);
  by_place.update({v.at(v.f2, 0.7f, "sofa")}, v.f2);
  ASSERT_EQ(by_place.objects().size(), 1u);
  EXPECT_EQ(by_place.objects()[0].label, "sofa");  // the best-scoring detection's
  EXPECT_NEAR(by_place.objects()[0].weight, 0.7, 1e-6);
  // Confirmation with association by place: two labels in two views confirm one object.
  c.confirm_views = 2;
  c.detection_threshold = 0.5;
  ObjectMemory both(c);
  both.update({v.at(v.f1, 0.3f, "chair")}, v.f1);
  both.update({v.at(v.f2, 0.2f, "object")}, v.f2);
  ASSERT_EQ(both.objects().size(), 1u);
  EXPECT_EQ(both.objects()[0].label, "chair");
  EXPECT_NEAR(both.objects()[0].weight, 1.0 - 0.7 * 0.8, 1e-6);
}

TEST(DetectionScore, ClassAgnosticMatchesAnyLabel) {
  ScoredView v;
  GroundTruthBox g;
  g.x0 = 10;
  g.y0 = 10;
  g.x1 = 50;
  g.y1 = 40;
  g.label = "wardrobe";
  v.gt = {g};
  Detection d;
  d.x0 = 11;
  d.y0 = 10;
  d.x1 = 50;
  d.y1 = 41;
  d.label = "object";
  d.score = 0.8f;
  v.detections = {d};
  const auto aware = scoreDetections({v});
  const auto agnostic = scoreDetections({v}, {0.1, 0.25, 0.5, 1.0}, {0.2, 0.5}, 0.5, true);
  EXPECT_EQ(aware.per_class.at("wardrobe").first, 0u);
  EXPECT_DOUBLE_EQ(aware.ap50, 0.0);
  EXPECT_EQ(agnostic.per_class.at("wardrobe").first, 1u);
  EXPECT_DOUBLE_EQ(agnostic.ap50, 1.0);
  EXPECT_DOUBLE_EQ(agnostic.thresholds[1].recall, 1.0);
}

}  // namespace
}  // namespace occamview
