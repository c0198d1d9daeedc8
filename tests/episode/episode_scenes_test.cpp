// Geometric (ActiveGAMER) episodes on real Sweet Home 3D scenes: the whole Studio and two single
// rooms. Completion Ratio over observable GT must rise with the budget and end well above its
// start.

#include <gtest/gtest.h>

#include <filesystem>

#include "occamview/episode/episode.h"
#include "occamview/scene/sh3d_importer.h"

namespace occamview {
namespace {

struct Case {
  const char* home;
  const char* room;
  double min_final_cr;  // observable C.R. at f200, %
};

class EpisodeScenes : public ::testing::TestWithParam<Case> {};

TEST_P(EpisodeScenes, CompletionRatioRisesWithTheBudget) {
  const std::string jar = Sh3dLibrary::defaultJarPath();
  if (!std::filesystem::exists(jar)) GTEST_SKIP() << "Sweet Home 3D jar absent at " << jar;
  const Case c = GetParam();
  Sh3dImportOptions opt;
  opt.room = c.room;
  const Scene scene = Sh3dLibrary(jar).importHome(c.home, opt);
  EpisodeConfig cfg;
  cfg.budgets = {40, 120, 200};
  cfg.eval.render_views = 0;
  Episode e(scene, cfg, "");
  const EpisodeResult r = e.run();
  ASSERT_EQ(r.budgets.size(), 3u);
  double prev = -1;
  for (const auto& b : r.budgets) {
    const double cr = b.metrics.observable.completion_ratio_pct;
    std::printf("%s %s f%d: observable C.R. %.2f %%, Comp. %.2f cm, Acc. %.2f cm, %zu Gaussians\n", c.home, c.room, b.budget, cr,
                b.metrics.observable.completion_cm, b.metrics.observable.accuracy_cm, b.metrics.gaussians);
    EXPECT_GT(cr, prev) << "f" << b.budget;
    prev = cr;
  }
  EXPECT_GT(prev, c.min_final_cr);
  EXPECT_GT(r.budgets.back().travelled_m, 3.0);
}

INSTANTIATE_TEST_SUITE_P(Sh3d, EpisodeScenes,
                         ::testing::Values(Case{"Studio", "", 45.0}, Case{"2BedroomApartment", "Living room", 60.0},
                                           Case{"Studio", "Bedroom", 60.0}),
                         [](const auto& tp) { return std::string(tp.param.home) + (tp.param.room[0] ? "_room" : ""); });

}  // namespace
}  // namespace occamview
