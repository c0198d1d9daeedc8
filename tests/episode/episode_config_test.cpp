// The episode config: YAML in, JSON and commented YAML out, errors naming the field.

#include "occamview/episode/episode_config.h"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <sstream>

#include "occamview/core/error.h"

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

// print → edit every field → load: every edit arrives (no section is printed twice, so none is
// shadowed by an earlier copy of itself), and printing the loaded config loads back the same.
TEST(EpisodeConfig, PrintedConfigWithEveryFieldEditedLoadsEveryEdit) {
  const EpisodeConfig defaults;
  const std::string printed = episodeConfigYaml(defaults);
  std::stringstream in(printed);
  std::string edited;
  std::vector<std::string> section, edited_paths;
  for (std::string line; std::getline(in, line);) {
    if (line.empty() || line[0] == '#') {
      edited += line + "\n";
      continue;
    }
    const std::size_t indent = line.find_first_not_of(' ') / 2;
    section.resize(indent);
    const std::size_t colon = line.find(':');
    const std::string key = line.substr(2 * indent, colon - 2 * indent);
    if (line.back() == ':') {
      section.push_back(key);
      edited += line + "\n";
      continue;
    }
    const std::size_t hash = line.find("  # ");
    const std::string value = line.substr(colon + 2, hash - colon - 2);
    std::string path;
    for (const auto& s : section) path += s + ".";
    path += key;
    std::string v = value;
    if (value == "true" || value == "false") {
      v = value == "true" ? "false" : "true";
    } else if (value[0] == '"') {
      v = "\"edited\"";
    } else if (value.find_first_not_of("-0123456789") == std::string::npos) {
      v = std::to_string(std::stoll(value) + 1);
    } else if (value.find_first_not_of("-0123456789.e+") == std::string::npos) {
      v = std::to_string(std::stod(value) * 2 + 0.25);
    }
    if (v != value) edited_paths.push_back(path);
    edited += line.substr(0, colon + 2) + v + line.substr(hash) + "\n";
  }
  EXPECT_GT(edited_paths.size(), 90u);  // every number, flag and string (98 today)
  const EpisodeConfig back = parseEpisodeConfig(edited, "edited");
  const auto j = nlohmann::json::parse(episodeConfigJson(back));
  const auto j0 = nlohmann::json::parse(episodeConfigJson(defaults));
  for (const auto& path : edited_paths) {
    nlohmann::json::json_pointer ptr("/" + [&] {
      std::string p = path;
      for (auto& ch : p) ch = ch == '.' ? '/' : ch;
      return p;
    }());
    EXPECT_NE(j.at(ptr), j0.at(ptr)) << path << " was printed, edited and not read back";
  }
  EXPECT_EQ(episodeConfigJson(parseEpisodeConfig(episodeConfigYaml(back), "reprinted")), episodeConfigJson(back));
}

TEST(EpisodeConfig, DuplicateKeysAreErrorsWithFileLineAndKey) {
  try {
    parseEpisodeConfig("occamview:\n  lambda: 0.1\nseed: 3\noccamview:\n  tau: 0.5\n", "dup.yaml");
    ADD_FAILURE() << "duplicate section accepted";
  } catch (const FormatError& e) {
    EXPECT_NE(std::string(e.what()).find("dup.yaml: line 4: duplicate key 'occamview'"), std::string::npos) << e.what();
  }
  try {
    parseEpisodeConfig("mapper: {iterations: 3, iterations: 4}\n", "flow.yaml");
    ADD_FAILURE() << "duplicate key accepted";
  } catch (const FormatError& e) {
    EXPECT_NE(std::string(e.what()).find("duplicate key 'mapper.iterations'"), std::string::npos) << e.what();
  }
  EXPECT_THROW(rejectDuplicateYamlKeys("a: 1\nb: [{c: 1, c: 2}]\n", "list.yaml"), FormatError);
  EXPECT_NO_THROW(rejectDuplicateYamlKeys("a: {b: 1}\nc: {b: 2}\n", "fine.yaml"));
}

TEST(EpisodeConfig, ADirectoryIsNotAConfigFile) { EXPECT_THROW(loadEpisodeConfig(::testing::TempDir()), IoError); }

// Each strategy checks its own settings (Registry::validate), for the built-ins and for a strategy
// a program registers: config validation runs the check only for the detector an episode uses.
std::unique_ptr<Detector> makeCheckedTestDetector(const DetectorSetup&) { return nullptr; }
void checkCheckedTestDetector(const DetectorSetup& setup) {
  if (setup.score_threshold < 0.5) throw ConfigError("detector.score_threshold: checked-test needs >= 0.5");
}

TEST(EpisodeConfig, EachDetectorChecksItsOwnSettings) {
  auto message = [](const EpisodeConfig& c) {
    try {
      c.validate();
      return std::string();
    } catch (const ConfigError& e) {
      return std::string(e.what());
    }
  };
  EpisodeConfig c;
  c.method = "occamview";
  c.detector_type = "external";
  EXPECT_NE(message(c).find("detector.command: required for detector.type external"), std::string::npos) << message(c);
  c.detector_type = "yolov8";
  EXPECT_NE(message(c).find("detector.model: required for detector.type yolov8"), std::string::npos) << message(c);
  c.method = "geometric";  // runs no detector: its settings are not its business
  EXPECT_EQ(message(c), "");
  static const bool registered = [] {
    detectorRegistry().add("checked-test", "a test detector with a check", makeCheckedTestDetector, checkCheckedTestDetector);
    return true;
  }();
  ASSERT_TRUE(registered);
  c.method = "occamview";
  c.detector_type = "checked-test";
  c.detector.score_threshold = 0.25;
  EXPECT_NE(message(c).find("checked-test needs >= 0.5"), std::string::npos) << message(c);
  c.detector.score_threshold = 0.6;
  EXPECT_EQ(message(c), "");
}

}  // namespace
}  // namespace occamview

#include <filesystem>
#include <fstream>

#include "occamview/episode/episode.h"
#include "occamview/episode/output_dir.h"
#include "occamview/episode/planning_dump.h"
#include "test_utils.h"

namespace occamview {
namespace {

namespace fs = std::filesystem;

// `run -o` and run_episode(out_dir=): a directory of the user's files is never touched; a run
// directory is replaced only when asked; never a mix of an old run and a new one.
TEST(RunDirectory, RefusesOtherFilesAndReplacesARunOnlyWhenAsked) {
  test::TempDir tmp;
  EXPECT_TRUE(prepareRunDirectory(tmp.str("new"), false));
  fs::create_directories(tmp.path() / "empty");
  EXPECT_FALSE(prepareRunDirectory(tmp.str("empty"), false));
  fs::create_directories(tmp.path() / "mine");
  std::ofstream(tmp.str("mine/data.csv")) << "1,2\n";
  EXPECT_THROW(prepareRunDirectory(tmp.str("mine"), true), ConfigError);
  EXPECT_TRUE(fs::exists(tmp.path() / "mine/data.csv"));
  std::ofstream(tmp.str("file")) << "x";
  EXPECT_THROW(prepareRunDirectory(tmp.str("file"), true), ConfigError);
  fs::create_directories(tmp.path() / "run");
  for (const char* f : {"config.json", "metrics.json", "map_f40.ply", "objects.json", "proxies.ply"}) {
    std::ofstream(tmp.str(std::string("run/") + f)) << "old";
  }
  // Run files by name alone do not make a run directory: only the marker does.
  EXPECT_THROW(prepareRunDirectory(tmp.str("run"), true), ConfigError);
  EXPECT_TRUE(fs::exists(tmp.path() / "run/objects.json"));
  writeOutputMarker(tmp.str("run"), runOutputKind());
  EXPECT_TRUE(isOutputDir(tmp.str("run"), runOutputKind()));
  EXPECT_THROW(prepareRunDirectory(tmp.str("run"), false), ConfigError);
  EXPECT_TRUE(fs::exists(tmp.path() / "run/objects.json"));
  // A file the run does not write is listed, and nothing is removed.
  std::ofstream(tmp.str("run/NOTES.txt")) << "mine";
  fs::create_directories(tmp.path() / "run/photos");
  try {
    prepareRunDirectory(tmp.str("run"), true);
    ADD_FAILURE() << "a run directory with the user's files was emptied";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("NOTES.txt, photos/"), std::string::npos) << e.what();
  }
  EXPECT_TRUE(fs::exists(tmp.path() / "run/map_f40.ply"));
  fs::remove(tmp.path() / "run/NOTES.txt");
  fs::remove(tmp.path() / "run/photos");
  std::ofstream(tmp.str("run/metrics.json.tmp.123.4")) << "an interrupted write";
  EXPECT_FALSE(prepareRunDirectory(tmp.str("run"), true));
  EXPECT_TRUE(fs::is_directory(tmp.path() / "run"));
  EXPECT_TRUE(fs::is_empty(tmp.path() / "run"));  // nothing of the old run is left to mix in
  // A marker of another kind, or a foreign one, is not a run's.
  writeOutputMarker(tmp.str("rendered"), renderOutputKind());
  EXPECT_FALSE(isOutputDir(tmp.str("rendered"), runOutputKind()));
  EXPECT_THROW(prepareRunDirectory(tmp.str("rendered"), true), ConfigError);
  fs::create_directories(tmp.path() / "fake");
  std::ofstream(tmp.str("fake/occamview-run.json")) << R"({"format": "something-else"})";
  EXPECT_THROW(prepareRunDirectory(tmp.str("fake"), true), ConfigError);
}

TEST(OutputFile, AnExistingFileNeedsOverwriteAndParentsAreMade) {
  test::TempDir tmp;
  prepareOutputFile(tmp.str("a/b/c.grid"), false);
  EXPECT_TRUE(fs::is_directory(tmp.path() / "a/b"));
  std::ofstream(tmp.str("a/b/c.grid")) << "x";
  EXPECT_THROW(prepareOutputFile(tmp.str("a/b/c.grid"), false), ConfigError);
  prepareOutputFile(tmp.str("a/b/c.grid"), true);
  EXPECT_THROW(prepareOutputFile(tmp.str("a"), true), ConfigError);  // a directory is never replaced
}

// select --dump on broken dumps: clear errors naming the file and field, never a crash.
TEST(PlanningDump, MalformedDumpsNameTheFileAndField) {
  test::TempDir tmp;
  const std::string good =
      R"({"schema": "occamview-planning-dump/1", "frame": 3, "method": "occamview", "config": {},
          "camera": {"width": 8, "height": 6, "fx": 4, "fy": 4, "cx": 3.5, "cy": 2.5},
          "candidates": [{"key": 1, "pose_tum": "0.5 0.5 0.5 0 0 0 1", "ig_geo": 1.0}],
          "objects": [{"label": "chair", "weight": 0.9, "centroid": [1, 1, 1], "extent_min": [0.9, 0.9, 0.9], "extent_max": [1.1, 1.1, 1.1]}],
          "grid": {"dims": [2, 2, 2], "origin": [0, 0, 0], "voxel_size": 1.0, "states_rle": [[0, 8]]},
          "ac": [null], "floor": [], "chosen": 0})";
  std::ofstream(tmp.str("good.json")) << good;
  EXPECT_EQ(loadPlanningDump(tmp.str("good.json")).candidates.size(), 1u);
  const std::vector<std::pair<std::string, std::string>> edits = {
      {R"("dims": [2, 2, 2])", R"("dims": [])"},
      {R"("centroid": [1, 1, 1])", R"("centroid": [])"},
      {R"("width": 8)", R"("width": 0)"},
      {R"("fx": 4)", R"("fx": -4)"},
      {R"(occamview-planning-dump/1)", R"(something-else)"},
      {R"("method": "occamview")", R"("method": 7)"},
      {R"("chosen": 0)", R"("chosen": 5)"},
      {R"("origin": [0, 0, 0])", R"("origin": [0, 0])"},
  };
  for (const auto& [from, to] : edits) {
    std::string text = good;
    text.replace(text.find(from), from.size(), to);
    std::ofstream(tmp.str("bad.json"), std::ios::trunc) << text;
    try {
      loadPlanningDump(tmp.str("bad.json"));
      ADD_FAILURE() << to << ": accepted";
    } catch (const FormatError& e) {
      EXPECT_NE(std::string(e.what()).find("bad.json"), std::string::npos) << e.what();
    }
  }
}

}  // namespace
}  // namespace occamview
