#include "occamview/core/camera.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "occamview/core/error.h"

using namespace occamview;

TEST(PinholeCamera, DefaultIsActiveGamerQuarter) {
  const PinholeCamera c = PinholeCamera::activeGamerQuarter();
  EXPECT_EQ(c.width, 300);
  EXPECT_EQ(c.height, 170);
  EXPECT_NEAR(c.hfovRad(), std::numbers::pi / 2, 1e-6);
  const PinholeCamera f = PinholeCamera::activeGamerFull();
  EXPECT_NEAR(f.hfovRad(), std::numbers::pi / 2, 1e-6);
  const PinholeCamera h = PinholeCamera::fromHfov(300, 170, std::numbers::pi / 2);
  EXPECT_FLOAT_EQ(h.fx, 150.f);
  EXPECT_FLOAT_EQ(h.cx, 149.5f);
  EXPECT_FLOAT_EQ(h.cy, 84.5f);
}

TEST(PinholeCamera, ProjectUnprojectRoundTrip) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> U(0.f, 1.f);
  for (const PinholeCamera& c : {PinholeCamera::activeGamerQuarter(), PinholeCamera::activeGamerFull()}) {
    for (int i = 0; i < 1000; ++i) {
      const Vec2f uv(U(rng) * c.width, U(rng) * c.height);
      const float d = 0.1f + 10.f * U(rng);
      const Vec3f p = c.unproject(uv, d);
      EXPECT_FLOAT_EQ(p.z(), d);
      EXPECT_LT((c.project(p) - uv).norm(), 1e-3f);
      EXPECT_LT((c.rayDirection(uv.x(), uv.y()) * d - p).norm(), 1e-4f);
    }
  }
}

TEST(PinholeCamera, ValidateRejectsBadSizes) {
  PinholeCamera c;
  c.width = 0;
  EXPECT_THROW(c.validate("cam"), ConfigError);
  c = {};
  c.fx = -1;
  EXPECT_THROW(c.validate("cam"), ConfigError);
  EXPECT_THROW(PinholeCamera::fromHfov(10, 10, 0.0), ConfigError);
}
