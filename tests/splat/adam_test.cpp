#include "occamview/splat/adam.h"

#include <gtest/gtest.h>

#include <cmath>

using namespace occamview;

TEST(Adam, MatchesTorchSemanticsStepByStep) {
  std::vector<float> p{1.f, -2.f, 0.5f};
  Adam adam({{&p, 0.1}});
  const std::vector<std::vector<float>> gs{{0.5f, -1.f, 0.f}, {0.f, 2.f, 0.f}, {0.f, 0.f, 0.f}};
  double m[3] = {0, 0, 0}, v[3] = {0, 0, 0}, ref[3] = {1, -2, 0.5};
  for (int t = 1; t <= 3; ++t) {
    adam.step({&gs[t - 1]});
    for (int i = 0; i < 3; ++i) {
      const double g = gs[t - 1][i];
      m[i] = 0.9 * m[i] + 0.1 * g;
      v[i] = 0.999 * v[i] + 0.001 * g * g;
      const double mh = m[i] / (1 - std::pow(0.9, t)), vh = v[i] / (1 - std::pow(0.999, t));
      ref[i] -= 0.1 * mh / (std::sqrt(vh) + 1e-15);
      EXPECT_NEAR(p[i], ref[i], 1e-5) << "t " << t << " i " << i;
    }
  }
  // A zero gradient after non-zero ones still moves the parameter (momentum).
  EXPECT_NE(p[0], 1.f - 0.1f);
  std::vector<float> wrong(2);
  EXPECT_ANY_THROW(adam.step({&wrong}));
}
