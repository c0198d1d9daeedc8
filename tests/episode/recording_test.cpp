// Recorded RGB-D sequences: the TUM association rule, the PFM round trip, and the reader's
// handling of what real recordings get wrong (unassociated frames, missing poses, depth of
// another size, bad files), each said or refused by name.

#include "occamview/episode/recording.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <random>

#include "occamview/core/error.h"
#include "occamview/core/png_io.h"
#include "occamview/core/trajectory_io.h"
#include "test_utils.h"

namespace occamview {
namespace {

// associate.py as written: every pair within reach sorted by difference, taken greedily.
std::vector<std::pair<std::size_t, std::size_t>> associateReference(const std::vector<double>& a, const std::vector<double>& b,
                                                                    double max_diff) {
  std::vector<std::tuple<double, std::size_t, std::size_t>> all;
  for (std::size_t i = 0; i < a.size(); ++i)
    for (std::size_t j = 0; j < b.size(); ++j)
      if (std::abs(a[i] - b[j]) < max_diff) all.emplace_back(std::abs(a[i] - b[j]), i, j);
  std::sort(all.begin(), all.end());
  std::vector<char> ua(a.size(), 0), ub(b.size(), 0);
  std::vector<std::pair<std::size_t, std::size_t>> out;
  for (const auto& [d, i, j] : all)
    if (!ua[i] && !ub[j]) ua[i] = ub[j] = 1, out.emplace_back(i, j);
  std::sort(out.begin(), out.end(), [&](const auto& x, const auto& y) { return a[x.first] < a[y.first]; });
  return out;
}

TEST(Recording, AssociationEqualsTheGreedyClosestFirstRule) {
  std::mt19937 rng(5);
  for (int t = 0; t < 200; ++t) {
    std::uniform_real_distribution<double> U(0.0, 2.0);
    std::vector<double> a(rng() % 40), b(rng() % 40);
    for (auto& v : a) v = std::round(U(rng) * 100) / 100;  // ties and exact distances included
    for (auto& v : b) v = std::round(U(rng) * 100) / 100 + (rng() % 2 ? 0.005 : 0.0);
    std::sort(a.begin(), a.end());
    EXPECT_EQ(associateStamps(a, b, 0.02), associateReference(a, b, 0.02)) << t;
  }
}

TEST(Recording, PfmRoundTripIsExact) {
  test::TempDir dir;
  std::mt19937 rng(2);
  DepthImage d(13, 7, 1);
  for (auto& v : d.values()) v = std::uniform_real_distribution<float>(0.f, 9.f)(rng);
  d.at(3, 4) = 0.f;
  writePfm(dir.str("d.pfm"), d);
  const DepthImage back = readPfm(dir.str("d.pfm"));
  ASSERT_EQ(back.width(), 13);
  ASSERT_EQ(back.height(), 7);
  EXPECT_EQ(back.values(), d.values());
  std::ofstream(dir.str("bad.pfm")) << "PF\n2 2\n-1\n";
  EXPECT_THROW(readPfm(dir.str("bad.pfm")), FormatError);
  std::ofstream(dir.str("short.pfm")) << "Pf\n2 2\n-1\nabc";
  EXPECT_THROW(readPfm(dir.str("short.pfm")), FormatError);
}

// A small TUM-layout recording: n frames of constant depth z at stamps 0.1 k; the colour and depth
// sizes, which stamps have a pose, and the depth stamps' offset chosen by the caller.
struct TumWriter {
  const test::TempDir& dir;
  int rgb_w = 8, rgb_h = 6, depth_w = 8, depth_h = 6;
  void write(int n, double depth_offset, const std::vector<int>& with_pose, const std::vector<int>& unpaired_depth = {}) const {
    std::filesystem::create_directories(dir.str("rec/rgb"));
    std::filesystem::create_directories(dir.str("rec/depth"));
    std::ofstream rgb(dir.str("rec/rgb.txt")), depth(dir.str("rec/depth.txt"));
    rgb << "# colour\n";
    std::vector<StampedPose> gt;
    for (int k = 0; k < n; ++k) {
      const double t = 0.1 * k;
      writePng8(dir.str("rec/rgb/" + std::to_string(k) + ".png"), ImageRgb8(rgb_w, rgb_h, 3, static_cast<std::uint8_t>(10 * k)));
      Image<std::uint16_t> mm(depth_w, depth_h, 1, static_cast<std::uint16_t>(5000 + 500 * k));
      mm.at(0, 0) = 0;  // a hole
      writePng16(dir.str("rec/depth/" + std::to_string(k) + ".png"), mm);
      rgb << t << " rgb/" << k << ".png\n";
      const bool unpaired = std::find(unpaired_depth.begin(), unpaired_depth.end(), k) != unpaired_depth.end();
      depth << t + depth_offset + (unpaired ? 0.05 : 0.0) << " depth/" << k << ".png\n";
      if (std::find(with_pose.begin(), with_pose.end(), k) != with_pose.end()) {
        Pose p = Pose::Identity();
        p.translation() = Vec3f(static_cast<float>(k), 0, 0);
        gt.push_back({t + 0.003, p});
      }
    }
    writeTumTrajectory(dir.str("rec/groundtruth.txt"), gt);
    std::ofstream(dir.str("rec/camera.json")) << R"({"width": 8, "height": 6, "fx": 5, "fy": 5, "cx": 3.5, "cy": 2.5})";
  }
};

TEST(Recording, FramesWithoutPoseOrPartnerAreLeftOutAndSaid) {
  test::TempDir dir;
  TumWriter{dir}.write(6, 0.004, {0, 1, 3, 4, 5}, {4});
  Recording r(dir.str("rec"), RecordingOptions{});
  // Frame 2 has no pose, frame 4's depth is 50 ms away: frames 0, 1, 3, 5 remain.
  ASSERT_EQ(r.size(), 4);
  EXPECT_DOUBLE_EQ(r.stamp(2), 0.1 * 3);
  const Frame f = r.frame(2);
  EXPECT_FLOAT_EQ(f.T_W_C.translation().x(), 3.f);
  EXPECT_FLOAT_EQ(f.depth.at(0, 0), 0.f);                     // the hole stays a hole
  EXPECT_FLOAT_EQ(f.depth.at(5, 3), (5000 + 1500) / 5000.f);  // TUM's 5000 per metre
  EXPECT_EQ(f.rgb.at(1, 1, 2), 30);
  ASSERT_EQ(r.notes().size(), 2u);
  EXPECT_NE(r.notes()[0].find("1 of 6 colour and 1 of 6 depth images have no partner"), std::string::npos) << r.notes()[0];
  EXPECT_NE(r.notes()[1].find("1 frames have no pose"), std::string::npos) << r.notes()[1];
  EXPECT_TRUE(r.planningFrame(0));  // every 10th frame by default
  EXPECT_FALSE(r.planningFrame(3));
  RecordingOptions few;
  few.max_frames = 2;
  few.every = 2;
  Recording r2(dir.str("rec"), few);
  EXPECT_EQ(r2.size(), 2);
  EXPECT_TRUE(r2.planningFrame(2));
}

TEST(Recording, DepthOfAnotherSizeIsResampledOrRefused) {
  test::TempDir dir;
  TumWriter w{dir};
  w.depth_w = 16, w.depth_h = 12;  // twice the camera's size: resampled, said once
  w.write(3, 0, {0, 1, 2});
  Recording r(dir.str("rec"), RecordingOptions{});
  for (int t = 0; t < 3; ++t) {
    const Frame f = r.frame(t);
    EXPECT_EQ(f.depth.width(), 8);
    EXPECT_EQ(f.depth.height(), 6);
    EXPECT_FLOAT_EQ(f.depth.at(4, 3), (5000 + 500 * t) / 5000.f);
  }
  ASSERT_EQ(r.notes().size(), 1u);
  EXPECT_NE(r.notes()[0].find("depth images of 16x12 resampled to the camera's 8x6"), std::string::npos) << r.notes()[0];
  TumWriter small{dir};
  small.rgb_w = 4, small.rgb_h = 3;  // colour at half the camera's size: resampled too
  small.write(2, 0, {0, 1});
  Recording rs(dir.str("rec"), RecordingOptions{});
  const Frame fs = rs.frame(1);
  EXPECT_EQ(fs.rgb.width(), 8);
  EXPECT_EQ(fs.rgb.at(7, 5, 0), 10);
  ASSERT_EQ(rs.notes().size(), 1u);
  EXPECT_NE(rs.notes()[0].find("colour images of 4x3 resampled to the camera's 8x6"), std::string::npos) << rs.notes()[0];
  TumWriter odd{dir};
  odd.depth_w = 10, odd.depth_h = 4;  // another aspect ratio: refused by name
  odd.write(1, 0, {0});
  Recording r2(dir.str("rec"), RecordingOptions{});
  try {
    r2.frame(0);
    ADD_FAILURE() << "a 10x4 depth under an 8x6 camera was accepted";
  } catch (const FormatError& e) {
    EXPECT_NE(std::string(e.what()).find("depth/0.png is 10x4, the camera 8x6"), std::string::npos) << e.what();
  }
}

TEST(Recording, BadFilesAreNamed) {
  test::TempDir dir;
  TumWriter{dir}.write(2, 0, {0, 1});
  const auto says = [&](const std::string& text) {
    try {
      Recording r(dir.str("rec"), RecordingOptions{});
      ADD_FAILURE() << "accepted; expected " << text;
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find(text), std::string::npos) << e.what();
    }
  };
  std::ofstream(dir.str("rec/camera.json")) << R"({"width": 8, "height": 6, "fx": "five", "fy": 5, "cx": 3.5, "cy": 2.5})";
  says("camera.json: fx is not a number");
  std::ofstream(dir.str("rec/camera.json")) << R"({"width": 8, "height": 6, "intrinsic_matrix": [5, 0, 0]})";
  says("intrinsic_matrix is not 9 numbers");
  std::ofstream(dir.str("rec/camera.json")) << R"({"width": 8, "height": 6, "fx": 5, "fy": 5, "cx": 3.5, "cy": 2.5})";
  std::ofstream(dir.str("rec/rgb.txt")) << "0.0 rgb/0.png\nnot a line\n";
  says("rgb.txt:2: expected 'timestamp filename'");
  std::ofstream(dir.str("rec/rgb.txt")) << "5.0 rgb/0.png\n";
  says("no frame has colour, depth and a pose");
  std::filesystem::remove(dir.str("rec/groundtruth.txt"));
  says("no trajectory");
  EXPECT_THROW(Recording(dir.str("nothing"), RecordingOptions{}), IoError);
}

TEST(Recording, OpenThreeDCameraFilesAreRead) {
  test::TempDir dir;
  std::ofstream(dir.str("c.json"))
      << R"({"width": 640, "height": 480, "intrinsic_matrix": [525, 0, 0, 0, 526, 0, 319.5, 239.5, 1]})";
  const RecordingCamera c = readRecordingCamera(dir.str("c.json"));
  EXPECT_EQ(c.camera.width, 640);
  EXPECT_FLOAT_EQ(c.camera.fx, 525.f);
  EXPECT_FLOAT_EQ(c.camera.fy, 526.f);
  EXPECT_FLOAT_EQ(c.camera.cy, 239.5f);
  EXPECT_EQ(c.depth_scale, 0);
}

}  // namespace
}  // namespace occamview
