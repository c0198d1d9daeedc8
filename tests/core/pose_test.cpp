#include "occamview/core/pose.h"

#include <gtest/gtest.h>

#include <random>

#include "occamview/core/aabb.h"
#include "occamview/core/error.h"

using namespace occamview;

TEST(Pose, TumTextRoundTripOnRandomPoses) {
  std::mt19937 rng(1);
  std::uniform_real_distribution<float> U(-5.f, 5.f);
  for (int i = 0; i < 200; ++i) {
    const Eigen::Quaternionf q = Eigen::Quaternionf::UnitRandom();
    const Pose T = poseFromTranslationQuaternion(Vec3f(U(rng), U(rng), U(rng)), q);
    const Pose R = parsePoseTum(formatPoseTum(T), "test");
    EXPECT_LT((T.matrix() - R.matrix()).cwiseAbs().maxCoeff(), 1e-6f);
  }
}

TEST(Pose, ParseRejectsBadText) {
  EXPECT_THROW(parsePoseTum("1 2 3", "p"), ConfigError);
  EXPECT_THROW(parsePoseTum("1 2 3 0 0 0 1 9", "p"), ConfigError);
  EXPECT_THROW(parsePoseTum("1 2 3 0 0 0 2", "p"), ConfigError);  // not a unit quaternion
  EXPECT_THROW(parsePoseTum("a b c d e f g", "p"), ConfigError);
  try {
    parsePoseTum("1 2", "--pose");
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("--pose"), std::string::npos);
  }
}

TEST(Pose, LookAtGivesOpenCvAxes) {
  const Pose T = lookAt(Vec3f(1, 2, 3), Vec3f(1, 0, 0));
  // Camera z = forward, x = right (−y world when looking along +x), y = down.
  EXPECT_TRUE(T.linear().col(2).isApprox(Vec3f(1, 0, 0)));
  EXPECT_TRUE(T.linear().col(0).isApprox(Vec3f(0, -1, 0)));
  EXPECT_TRUE(T.linear().col(1).isApprox(Vec3f(0, 0, -1)));
  EXPECT_NEAR(T.linear().determinant(), 1.f, 1e-6f);
  EXPECT_THROW(lookAt(Vec3f::Zero(), Vec3f::UnitZ()), ConfigError);
}

TEST(Aabb, CornersAreTheEightVerticesAndEdgesDifferInOneBit) {
  const Vec3d lo(-1.5, 0.25, 2.0), hi(0.5, 3.0, 2.5);
  std::vector<Vec3d> seen;
  for (int k = 0; k < 8; ++k) {
    const Vec3d c = boxCorner(lo, hi, k);
    for (int a = 0; a < 3; ++a) EXPECT_EQ(c[a], (k >> a) & 1 ? hi[a] : lo[a]);
    for (const Vec3d& s : seen) EXPECT_NE(s, c);
    seen.push_back(c);
    // Corners k and k ^ (1 << a) differ along axis a only.
    for (int a = 0; a < 3; ++a) {
      const Vec3d d = boxCorner(lo, hi, k ^ (1 << a)) - c;
      EXPECT_EQ(std::abs(d[a]), hi[a] - lo[a]);
      EXPECT_EQ(d.norm(), std::abs(d[a]));
    }
  }
  Aabb b;
  b.extend(Vec3f(1, 2, 3));
  b.extend(Vec3f(-1, 5, 4));
  EXPECT_EQ(b.corner(0), b.min);
  EXPECT_EQ(b.corner(7), b.max);
  EXPECT_EQ(b.corner(2), Vec3f(-1, 5, 3));
}

#include <fstream>

#include "occamview/core/trajectory_io.h"
#include "test_utils.h"

TEST(TrajectoryIo, RoundTripAndErrors) {
  test::TempDir tmp;
  std::vector<StampedPose> ps;
  for (int i = 0; i < 5; ++i) {
    ps.push_back({i * 0.5, poseFromTranslationQuaternion(Vec3f(i, 2.f * i, 1), Eigen::Quaternionf::UnitRandom())});
  }
  writeTumTrajectory(tmp.str("t.txt"), ps);
  const auto r = readTumTrajectory(tmp.str("t.txt"));
  ASSERT_EQ(r.size(), ps.size());
  for (std::size_t i = 0; i < ps.size(); ++i) {
    EXPECT_DOUBLE_EQ(r[i].t, ps[i].t);
    EXPECT_LT((r[i].T_W_C.matrix() - ps[i].T_W_C.matrix()).cwiseAbs().maxCoeff(), 1e-6f);
  }
  std::ofstream(tmp.str("bad.txt")) << "# c\n0 1 2 3 0 0 0 1\n1 1 2\n";
  try {
    readTumTrajectory(tmp.str("bad.txt"));
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("bad.txt:3"), std::string::npos);
  }
  EXPECT_THROW(readTumTrajectory(tmp.str("none.txt")), IoError);
}
