// The episode config: YAML in, JSON and commented YAML out, errors naming the field.

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "occamview/core/error.h"
#include "occamview/episode/episode_config.h"

namespace occamview {
namespace {

TEST(EpisodeConfig, YamlSetsNestedFieldsAndKeepsTheRest) {
  const EpisodeConfig c = parseEpisodeConfig(
      "seed: 42\nbudgets: [10, 20]\nmapper:\n  iterations: 7\n  raster:\n    near_m: 0.3\n"
      "grid: {shell: resolve}\ncandidates:\n  stages:\n    - {lattice_m: 2.0, heights_m: [1.2], views: 3}\n",
      "test.yaml");
  EXPECT_EQ(c.seed, 42u);
  EXPECT_EQ(c.budgets, (std::vector<int>{10, 20}));
  EXPECT_EQ(c.mapper.iterations, 7);
  EXPECT_DOUBLE_EQ(c.mapper.raster.near_m, 0.3);
  EXPECT_EQ(c.grid.shell, ShellRule::kResolve);
  ASSERT_EQ(c.candidates.stages.size(), 1u);
  EXPECT_DOUBLE_EQ(c.candidates.stages[0].lattice_m, 2.0);
  EXPECT_EQ(c.candidates.stages[0].views, 3);
  EXPECT_EQ(c.mapper.window_pixels, EpisodeConfig{}.mapper.window_pixels);
}

void expectError(const std::string& yaml, const std::string& needle) {
  try {
    parseEpisodeConfig(yaml, "bad.yaml");
    ADD_FAILURE() << "no error for " << yaml;
  } catch (const Error& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("bad.yaml"), std::string::npos) << msg;
    EXPECT_NE(msg.find(needle), std::string::npos) << msg;
  }
}

TEST(EpisodeConfig, BadInputNamesFileKeyAndValue) {
  expectError("mapper:\n  iteratons: 3\n", "mapper.iteratons");
  expectError("seed: lots\n", "'lots'");
  expectError("budgets: 40\n", "budgets");
  expectError("grid: {shell: sometimes}\n", "activegamer | resolve");
  expectError("candidates: {stages: [{lattice_m: 1, viewz: 3, heights_m: [1]}]}\n", "viewz");
  expectError("[1, 2]\n", "map");
  expectError("a: [\n", "YAML");
  EpisodeConfig c;
  c.budgets = {40, 40};
  EXPECT_THROW(c.validate(), ConfigError);
}

TEST(EpisodeConfig, ReferenceYamlRoundTripsEveryField) {
  EpisodeConfig c;
  c.seed = 1999;
  c.mapper.lr_means = 3e-4;
  c.eval.gt_points = 1234;
  c.grid.integrator = IntegratorType::kRaycast;
  const std::string yaml = episodeConfigYaml(c);
  const EpisodeConfig back = parseEpisodeConfig(yaml, "reference");
  EXPECT_EQ(episodeConfigJson(back), episodeConfigJson(c));
  EXPECT_NE(episodeConfigJson(back), episodeConfigJson(EpisodeConfig{}));
  // Every line of the reference carries a comment: every field is documented.
  std::stringstream ss(yaml);
  for (std::string line; std::getline(ss, line);) {
    if (line.empty() || line.back() == ':' || line[0] == '#') continue;
    EXPECT_NE(line.find("  # "), std::string::npos) << line;
  }
  const auto j = nlohmann::json::parse(episodeConfigJson(c));
  EXPECT_EQ(j["mapper"]["raster"]["near_m"], 0.2);
  EXPECT_EQ(j["grid"]["integrator"], "raycast");
}

}  // namespace
}  // namespace occamview
