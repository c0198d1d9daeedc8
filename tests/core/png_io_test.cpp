#include "occamview/core/png_io.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <random>

#include "occamview/core/error.h"
#include "test_utils.h"

using namespace occamview;

TEST(PngIo, RoundTrip8And16Bit) {
  test::TempDir tmp;
  std::mt19937 rng(3);
  ImageRgb8 rgb(37, 21, 3);
  for (auto& v : rgb.values()) v = static_cast<std::uint8_t>(rng());
  writePng8(tmp.str("a.png"), rgb);
  EXPECT_EQ(readPng8(tmp.str("a.png")).values(), rgb.values());
  Image<std::uint16_t> d(19, 11, 1);
  for (auto& v : d.values()) v = static_cast<std::uint16_t>(rng());
  writePng16(tmp.str("d.png"), d);
  EXPECT_EQ(readPng16(tmp.str("d.png")).values(), d.values());
  // Only the two images are left: no temporary file.
  int files = 0;
  for (const auto& e : std::filesystem::directory_iterator(tmp.path())) {
    ++files;
    EXPECT_EQ(e.path().filename().string().find(".tmp"), std::string::npos) << e.path();
  }
  EXPECT_EQ(files, 2);
}

TEST(PngIo, DepthMillimetres) {
  DepthImage d(3, 1, 1);
  d.at(0, 0) = 0.f;
  d.at(1, 0) = 1.2344f;
  d.at(2, 0) = 100.f;
  const auto mm = depthToMillimetres(d);
  EXPECT_EQ(mm.at(0, 0), 0);
  EXPECT_EQ(mm.at(1, 0), 1234);
  EXPECT_EQ(mm.at(2, 0), 65535);
  const auto tum = depthToUnits(d, 5000.0);  // the TUM RGB-D scale
  EXPECT_EQ(tum.at(0, 0), 0);
  EXPECT_EQ(tum.at(1, 0), 6172);
  EXPECT_EQ(tum.at(2, 0), 65535);
}

TEST(PngIo, BadFilesAreClearErrors) {
  test::TempDir tmp;
  EXPECT_THROW(readPng8(tmp.str("missing.png")), IoError);
  std::ofstream(tmp.str("bad.png")) << "not a png";
  try {
    readPng8(tmp.str("bad.png"));
    FAIL();
  } catch (const FormatError& e) {
    EXPECT_NE(std::string(e.what()).find("bad.png"), std::string::npos);
  }
  ImageRgb8 rgb(4, 4, 3);
  writePng8(tmp.str("rgb.png"), rgb);
  EXPECT_THROW(readPng16(tmp.str("rgb.png")), FormatError);
  EXPECT_THROW(writePng8(tmp.str("nodir/x.png"), rgb), IoError);
}

TEST(PngIo, ReadsTheRealTumDepthFrame) {
  const std::string p = test::sharedDir() + "/data/rgbd/TUM_depth.png";
  if (!std::filesystem::exists(p)) GTEST_SKIP() << "shared RGB-D frame absent: " << p;
  const auto d = readPng16(p);
  EXPECT_EQ(d.width(), 640);
  EXPECT_EQ(d.height(), 480);
  const auto c = readPng8(test::sharedDir() + "/data/rgbd/TUM_color.png");
  EXPECT_EQ(c.channels(), 3);
}
