// The command-line interface on bad input, as a user meets it: every command runs the real binary
// under `timeout`, so a hang fails the test (exit 124) instead of stalling the suite, and each
// refusal is checked for its message and for what it left on disk.

#include <fcntl.h>
#include <gtest/gtest.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <string>

#include "occamview/core/pose.h"
#include "occamview/scene/primitives.h"
#include "occamview/scene/scene_io.h"
#include "test_utils.h"

namespace occamview {
namespace {

namespace fs = std::filesystem;
using test::slurp;

struct Result {
  int rc = -1;
  std::string out, err;
};

// A short episode on the analytic box room: 6 frames, a small evaluation.
constexpr const char* kShort =
    " --budgets 6 --set eval.gt_points=3000 --set eval.gt_density_per_m2=0 --set eval.render_views=1 -q";

class Cli : public ::testing::Test {
 protected:
  test::TempDir dir;
  std::string scene;

  void SetUp() override {
    Scene s = makeBoxRoom(BoxRoomConfig{Vec3f(5.f, 4.f, 2.5f), true, Vec3f(3.f, 1.5f, 0.f), 0.6f});
    s.start_T_W_C = lookAt(Vec3f(1.0f, 1.0f, 1.4f), (Vec3f(3.3f, 1.8f, 0.3f) - Vec3f(1.0f, 1.0f, 1.4f)).normalized());
    scene = dir.str("box");
    writeSceneDir(s, scene);
  }

  // `occamview ARGS` with a time limit; stdout and stderr kept apart.
  Result run(const std::string& args, int timeout_s = 120) const {
    static int n = 0;
    const std::string out = dir.str("cmd" + std::to_string(n) + ".out"), err = dir.str("cmd" + std::to_string(n) + ".err");
    ++n;
    // The evaluation cache in the test's directory, never the user's.
    const std::string cmd = "cd " + dir.str() + " && XDG_CACHE_HOME=" + dir.str("xdg-cache") + " timeout -s KILL " +
                            std::to_string(timeout_s) + " " + OCCAMVIEW_CLI + " " + args + " > " + out + " 2> " + err +
                            " < /dev/null";
    const int status = std::system(cmd.c_str());
    Result r;
    r.rc = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
    r.out = slurp(out);
    r.err = slurp(err);
    return r;
  }
  std::string write(const std::string& name, const std::string& text) const {
    const fs::path p = dir.path() / name;
    fs::create_directories(p.parent_path());
    std::ofstream(p) << text;
    return p.string();
  }
  std::set<std::string> entries(const std::string& d) const {
    std::set<std::string> s;
    for (const auto& e : fs::directory_iterator(dir.path() / d)) s.insert(e.path().filename().string());
    return s;
  }
};

#define EXPECT_REFUSED(r, text)                                                                       \
  do {                                                                                                \
    EXPECT_EQ((r).rc, 1) << (r).err;                                                                  \
    EXPECT_NE((r).err.find("occamview: error: "), std::string::npos) << (r).err;                      \
    EXPECT_NE((r).err.find(text), std::string::npos) << "expected '" << (text) << "' in " << (r).err; \
  } while (0)

std::size_t planningLinesOf(const std::string& text) {
  return static_cast<std::size_t>(std::count(text.begin(), text.end(), '\n'));
}

// --- run with an external detector -------------------------------------------------------------

TEST_F(Cli, RunWithAnExternalDetectorWritesAFreshRunAndReplacesOne) {
  const std::string det = write("det.sh",
                                "while read line; do echo '{\"detections\": [{\"box\": [10, 10, 120, 90], "
                                "\"label\": \"box\", \"score\": 0.9}]}'; done\n");
  const std::string ext = " --method occamview --set detector.type=external --set detector.command='sh " + det + "'";
  const Result fresh = run("run --scene box -o NEWDIR" + ext + kShort);
  ASSERT_EQ(fresh.rc, 0) << fresh.err;
  EXPECT_TRUE(fs::exists(dir.path() / "NEWDIR/metrics.json"));
  EXPECT_TRUE(fs::exists(dir.path() / "NEWDIR/occamview-run.json"));
  EXPECT_TRUE(fs::exists(dir.path() / "NEWDIR/detector_frames/frame_000000.png"));
  const Result again = run("run --scene box -o NEWDIR" + ext + kShort);
  EXPECT_REFUSED(again, "--overwrite");
  const Result replaced = run("run --scene box -o NEWDIR --overwrite" + ext + kShort);
  ASSERT_EQ(replaced.rc, 0) << replaced.err;
  EXPECT_TRUE(fs::exists(dir.path() / "NEWDIR/metrics.json"));
  EXPECT_TRUE(nlohmann::json::parse(slurp(dir.path() / "NEWDIR/metrics.json"))["complete"].get<bool>());
}

TEST_F(Cli, RunGoesOnWhenTheExternalDetectorDiesMidRun) {
  // Answers the first request, then exits: later detections fail, the run completes and its
  // planning log says so.
  const std::string det = write("once.sh", "read line; echo '{\"detections\": []}'; exit 0\n");
  const Result r =
      run("run --scene box -o R --method occamview --set detector.type=external --set detection_every=1 "
          "--set detect_along_path=true --set detector.command='sh " +
          det + "' --budgets 60 --set eval.gt_points=3000 --set eval.gt_density_per_m2=0 --set eval.render_views=1 -q");
  ASSERT_EQ(r.rc, 0) << r.err;
  EXPECT_NE(r.err.find("warning: detector"), std::string::npos) << r.err;
  EXPECT_TRUE(nlohmann::json::parse(slurp(dir.path() / "R/metrics.json"))["complete"].get<bool>());
  // The failed updates are in the planning log of the step after them.
  EXPECT_NE(slurp(dir.path() / "R/planning.jsonl").find("\"errors\""), std::string::npos);
}

// The example client of protocol 2 (examples/detectors/depth_masks.py, numpy only) reads each
// request's depth PNG and answers with a run-length mask: the run's memory holds its object, and
// nothing went wrong on the way.
TEST_F(Cli, TheDepthMaskExampleClientRunsInAnEpisode) {
  if (!fs::exists("/usr/bin/python3") || std::system("/usr/bin/python3 -c 'import numpy' 2>/dev/null") != 0) {
    GTEST_SKIP() << "needs Debian's python3 with numpy";
  }
  const std::string client = std::string(OCCAMVIEW_SOURCE_DIR) + "/examples/detectors/depth_masks.py";
  const Result r =
      run("run --scene box -o R --method occamview --set detector.type=external --set detector.command='/usr/bin/python3 " +
          client + "'" + kShort);
  ASSERT_EQ(r.rc, 0) << r.err;
  EXPECT_EQ(r.err.find("warning: detector"), std::string::npos) << r.err;
  const auto objects = nlohmann::json::parse(slurp(dir.path() / "R/objects.json"));
  ASSERT_GE(objects["objects"].size(), 1u) << slurp(dir.path() / "R/planning.jsonl");
  EXPECT_EQ(objects["objects"][0]["label"], "object");
  EXPECT_TRUE(fs::exists(dir.path() / "R/detector_frames/frame_000000_depth.png"));
}

// With confirmation on, what was seen too weakly or in too few views is listed as tentative in
// objects.json and is not in the memory the selector reads.
TEST_F(Cli, UnconfirmedDetectionsAreListedAsTentative) {
  const Result r =
      run("run --scene box -o R --method occamview --set detector.type=segments --set memory.confirm_views=100"
          " --set memory.confirm_floor=0.01 --set detector.score_threshold=0.99 --budgets 12"
          " --set eval.gt_points=3000 --set eval.gt_density_per_m2=0 --set eval.render_views=1 -q");
  ASSERT_EQ(r.rc, 0) << r.err;
  const auto j = nlohmann::json::parse(slurp(dir.path() / "R/objects.json"));
  EXPECT_TRUE(j["objects"].empty());
  ASSERT_TRUE(j.contains("tentative"));
  EXPECT_GE(j["tentative"].size(), 1u);
  EXPECT_GT(j["tentative"][0]["points"].get<int>(), 0);
}

// --- recorded frames: export and replay --------------------------------------------------------

// An episode's frames exported in the TUM layout and replayed in the same scene with the same
// config are the same computation: maps, memory, planning records (candidate scores, choices),
// metrics and trajectory byte for byte.
TEST_F(Cli, AReplayOfAnExportedEpisodeIsTheEpisode) {
  const std::string cfg =
      " --method occamview --set detector.type=segments --set detection_every=2 --budgets 8,16 --set eval.gt_points=3000"
      " --set eval.gt_density_per_m2=0 --set eval.render_views=1 -q";
  const Result run_r = run("run --scene box -o R --export-frames E" + cfg);
  ASSERT_EQ(run_r.rc, 0) << run_r.err;
  for (const char* f : {"rgb.txt", "depth.txt", "groundtruth.txt", "camera.json", "rgb/000015.png", "depth/000015.png"})
    EXPECT_TRUE(fs::exists(dir.path() / "E" / f)) << f;
  const Result rep = run("replay E --scene box -o P" + cfg);
  ASSERT_EQ(rep.rc, 0) << rep.err;
  for (const char* f : {"map_f8.ply", "map_f16.ply", "objects.json", "planning.jsonl", "metrics.json", "trajectory.txt"}) {
    const std::string a = slurp(dir.path() / "R" / f), b = slurp(dir.path() / "P" / f);
    EXPECT_FALSE(a.empty()) << f;
    EXPECT_TRUE(a == b) << f << " differs between the episode and its replay";
  }
  EXPECT_NE(slurp(dir.path() / "P/planning.jsonl").find("\"chosen\""), std::string::npos);
  EXPECT_GE(nlohmann::json::parse(slurp(dir.path() / "P/objects.json"))["objects"].size(), 1u);
  // The export directory is never overwritten.
  EXPECT_REFUSED(run("run --scene box -o R2 --export-frames E" + cfg), "E exists and is not an empty directory");
}

// A recording as users have them: no exact twins, poses missing for some frames, a colour image
// without depth, no scene. The replay says what it left out and writes a run directory.
TEST_F(Cli, ARecordingWithGapsReplaysAndSaysWhatItLeftOut) {
  ASSERT_EQ(run("run --scene box -o R --export-frames E --budgets 12 --set eval.gt_points=3000 --set eval.gt_density_per_m2=0"
                " --set eval.render_views=1 -q")
                .rc,
            0);
  fs::remove(dir.path() / "E/poses.txt");
  fs::remove(dir.path() / "E/occamview_frames.json");
  for (const auto& e : fs::directory_iterator(dir.path() / "E/depth"))
    if (e.path().extension() == ".pfm") fs::remove(e.path());
  // Drop the poses of frames 3 and 4; a colour image at a stamp no depth image is near.
  std::istringstream gt(slurp(dir.path() / "E/groundtruth.txt"));
  std::string kept;
  int n = 0;
  for (std::string line; std::getline(gt, line);) {
    if (line[0] != '#' && (n == 3 || n == 4)) {
      ++n;
      continue;
    }
    if (line[0] != '#') ++n;
    kept += line + "\n";
  }
  write("E/groundtruth.txt", kept);
  write("E/rgb.txt", slurp(dir.path() / "E/rgb.txt") + "99.0 rgb/000000.png\n");
  const Result r = run("replay E -o P --every 4 --budgets 10");
  ASSERT_EQ(r.rc, 0) << r.err;
  EXPECT_NE(r.err.find("1 of 13 colour and 0 of 12 depth images have no partner"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("2 frames have no pose"), std::string::npos) << r.err;
  EXPECT_NE(r.out.find("replayed 10 frames"), std::string::npos) << r.out;
  const auto replay = nlohmann::json::parse(slurp(dir.path() / "P/replay.json"));
  EXPECT_EQ(replay["recorded_frames"], 10);
  EXPECT_EQ(replay["notes"].size(), 2u);
  EXPECT_FALSE(replay["evaluated"].get<bool>());
  EXPECT_TRUE(fs::exists(dir.path() / "P/map_f10.ply"));
  EXPECT_EQ(planningLinesOf(slurp(dir.path() / "P/planning.jsonl")), 3u);  // frames 0, 4, 8
  EXPECT_EQ(run("summary P").rc, 0);
  // The viewer reads a replay (no GT mesh without a scene); a build without Node.js has no viewer
  // script and says so instead.
  const Result v = run("view P -o V");
  if (v.err.find("it is bundled from viewer/") == std::string::npos) {
    EXPECT_EQ(v.rc, 0) << v.err;
    EXPECT_TRUE(fs::exists(dir.path() / "V/index.html"));
  }
  // What cannot run on recorded frames is refused before anything is written.
  EXPECT_REFUSED(run("replay E -o Q --set detector.type=oracle"), "oracle reads the simulator's instance image");
  EXPECT_FALSE(fs::exists(dir.path() / "Q"));
  EXPECT_REFUSED(run("replay E -o Q --set detector.resolution=600x340"), "detector.resolution");
}

// The external detector of protocol 2 (the example client's depth masks) in a replay.
TEST_F(Cli, TheDepthMaskClientRunsInAReplay) {
  if (std::system("/usr/bin/python3 -c 'import numpy' 2>/dev/null") != 0) GTEST_SKIP() << "needs Debian's python3 with numpy";
  ASSERT_EQ(run("run --scene box -o R --export-frames E" + std::string(kShort)).rc, 0);
  const std::string client = std::string(OCCAMVIEW_SOURCE_DIR) + "/examples/detectors/depth_masks.py";
  const Result r = run("replay E -o P --set detector.type=external --set detector.command='/usr/bin/python3 " + client + "' -q");
  ASSERT_EQ(r.rc, 0) << r.err;
  EXPECT_EQ(r.err.find("warning: detector"), std::string::npos) << r.err;
  EXPECT_GE(nlohmann::json::parse(slurp(dir.path() / "P/objects.json"))["objects"].size(), 1u);
}

// The real Kinect frame (TUM RGB-D via Open3D's test data) as a one-frame sequence: YOLOv8n finds
// its chairs, the model-free segments find objects too, and the memory lifts them.
TEST_F(Cli, TheRealTumFrameReplaysWithARealDetector) {
  const std::string d = test::sharedDir() + "/data/rgbd/";
  const std::string model = test::sharedDir() + "/models/yolov8n_coco_fp32_cv46.onnx";
  if (!fs::exists(d + "TUM_color.png") || !fs::exists(model)) GTEST_SKIP() << "no ../shared/data/rgbd or YOLOv8n model";
  const std::string frame =
      "replay --color " + d + "TUM_color.png --depth " + d + "TUM_depth.png --camera " + d + "camera_primesense.json -q";
  const Result y = run(frame + " -o Y --set detector.type=yolov8 --set detector.model=" + model);
  ASSERT_EQ(y.rc, 0) << y.err;
  const auto objects = nlohmann::json::parse(slurp(dir.path() / "Y/objects.json"))["objects"];
  int chairs = 0;
  for (const auto& o : objects) {
    chairs += o["label"] == "chair";
    // In front of the camera (+x), within the Kinect's range.
    EXPECT_GT(o["centroid"][0].get<double>(), 0.5);
    EXPECT_LT(o["centroid"][0].get<double>(), 5.0);
  }
  EXPECT_GE(chairs, 2) << y.out;
  EXPECT_NE(y.out.find("chair at"), std::string::npos) << y.out;
  const Result s = run(frame + " -o S");
  ASSERT_EQ(s.rc, 0) << s.err;
  EXPECT_GE(nlohmann::json::parse(slurp(dir.path() / "S/objects.json"))["objects"].size(), 3u);
  EXPECT_TRUE(fs::exists(dir.path() / "S/map_f1.ply"));
}

// --- YAML that would hang or crash the readers -------------------------------------------------

std::string aliasBomb() {
  std::string y = "a: &a [x, x, x, x, x, x, x, x, x, x]\n";
  const char* names = "abcdefghi";
  for (int i = 1; i < 9; ++i) {
    const std::string prev(1, names[i - 1]), cur(1, names[i]);
    y += cur + ": &" + cur + " [";
    for (int k = 0; k < 10; ++k) y += (k ? ", *" : "*") + prev;
    y += "]\n";
  }
  return y;
}

TEST_F(Cli, ARecursiveAliasIsRefusedInsteadOfOverflowingTheStack) {
  write("rec.yaml", "grid: &a {surface_dist_m: [1, *a]}\n");
  write("rec_proto.yaml",
        "name: p\nscenes: &s [{name: box, dir: box, x: *s}]\nbudgets: [6]\nseeds: [0]\n"
        "methods: [{name: g, config: {method: geometric}}]\n");
  const std::pair<std::string, std::string> cases[] = {{"run --scene box -o R --config rec.yaml", "rec.yaml: line 1"},
                                                       {"sweep rec_proto.yaml --dry-run", "rec_proto.yaml: line 2"}};
  for (const auto& [args, where] : cases) {
    const Result r = run(args, 30);
    EXPECT_REFUSED(r, "recursive alias");
    EXPECT_NE(r.err.find(where), std::string::npos) << args << ": " << r.err;
  }
}

TEST_F(Cli, AnAliasBombIsRefusedByEveryConfigReaderWithItsLine) {
  write("bomb.yaml", aliasBomb());
  write("bomb_proto.yaml", aliasBomb() +
                               "name: p\nscenes: [{name: box, dir: box}]\nbudgets: [6]\nseeds: [0]\n"
                               "methods: [{name: g, config: {method: geometric}}]\n");
  for (const std::string& args :
       {std::string("run --scene box -o R --config bomb.yaml"), std::string("detect --scene box -o D --config bomb.yaml"),
        std::string("sweep bomb_proto.yaml --dry-run")}) {
    const Result r = run(args, 30);
    EXPECT_REFUSED(r, "line ");
    EXPECT_NE(r.err.find("100000 nodes"), std::string::npos) << args << ": " << r.err;
  }
  // A --set value is YAML too.
  std::string set_value = "&a [x,x,x,x,x,x,x,x,x,x]";
  for (int i = 0; i < 6; ++i) set_value = "[" + set_value + ", *a, *a, *a, *a, *a, *a, *a, *a, *a]";
  const Result s = run("run --scene box -o R --set 'budgets=" + set_value + "'", 30);
  EXPECT_EQ(s.rc, 1) << s.err;
  EXPECT_FALSE(fs::exists(dir.path() / "R"));
}

TEST_F(Cli, DeepNestingIsRefusedNamingTheFileTheLineAndTheLimit) {
  write("deep.yaml", "mapper: " + std::string(10000, '[') + std::string(10000, ']') + "\n");
  const Result r = run("run --scene box -o R --config deep.yaml", 30);
  EXPECT_REFUSED(r, "deep.yaml: line 1: nested deeper than 64 levels");
}

// --- inputs that are not regular files ---------------------------------------------------------

TEST_F(Cli, AFifoAsConfigOrAsMeshPlyIsRefusedInsteadOfBlocking) {
  ASSERT_EQ(mkfifo(dir.str("fifo.yaml").c_str(), 0644), 0);
  EXPECT_REFUSED(run("run --scene box -o R --config fifo.yaml", 30), "fifo.yaml is a FIFO");
  fs::copy(dir.path() / "box", dir.path() / "fifo_scene", fs::copy_options::recursive);
  fs::remove(dir.path() / "fifo_scene/mesh.ply");
  ASSERT_EQ(mkfifo(dir.str("fifo_scene/mesh.ply").c_str(), 0644), 0);
  EXPECT_REFUSED(run("scene info fifo_scene", 30), "mesh.ply is a FIFO");
  EXPECT_REFUSED(run("run --scene fifo_scene -o R", 30), "mesh.ply is a FIFO");
  EXPECT_FALSE(fs::exists(dir.path() / "R"));
}

TEST_F(Cli, ASymlinkLoopIsSaidAsSuch) {
  fs::create_symlink(dir.path() / "loop_b", dir.path() / "loop_a");
  fs::create_symlink(dir.path() / "loop_a", dir.path() / "loop_b");
  const Result r = run("scene info loop_a", 30);
  EXPECT_REFUSED(r, "oo many levels of symbolic links");
  EXPECT_EQ(r.err.find("unexpected"), std::string::npos) << r.err;
  const Result m = run("run --scene box -o loop_a" + std::string(kShort), 30);
  EXPECT_REFUSED(m, "oo many levels of symbolic links");
}

TEST_F(Cli, AReadOnlyOrFileOutputIsAnOrdinaryError) {
  write("plain.txt", "mine\n");
  const Result f = run("run --scene box -o plain.txt" + std::string(kShort), 30);
  EXPECT_REFUSED(f, "plain.txt");
  EXPECT_EQ(slurp(dir.path() / "plain.txt"), "mine\n");
  if (geteuid() != 0) {  // root writes into read-only directories anyway
    fs::create_directories(dir.path() / "ro");
    fs::permissions(dir.path() / "ro", fs::perms::owner_read | fs::perms::owner_exec);
    const Result r = run("render --scene box -o ro/x", 30);
    EXPECT_REFUSED(r, "ro/x");
    EXPECT_EQ(r.err.find("unexpected"), std::string::npos) << r.err;
    fs::permissions(dir.path() / "ro", fs::perms::owner_all);
  }
  const Result g = run("grid build --scene box -o plain.txt/sub.grid", 30);
  EXPECT_EQ(g.rc, 1) << g.err;
  EXPECT_EQ(g.err.find("unexpected"), std::string::npos) << g.err;
}

// --- what --overwrite may remove ---------------------------------------------------------------

TEST_F(Cli, ADirectoryOfTheUsersWithAConfigJsonIsNeverARunDirectory) {
  write("U/config.json", "{}\n");
  write("U/thesis.txt", "chapter 1\n");
  write("U/src/main.cpp", "int main() {}\n");
  for (const char* flag : {"", " --overwrite"}) {
    const Result r = run("run --scene box -o U" + std::string(flag) + kShort);
    EXPECT_REFUSED(r, "not a run directory");
    EXPECT_EQ(r.err.find("replaces it"), std::string::npos) << r.err;  // no advice that would delete them
  }
  EXPECT_EQ(entries("U"), (std::set<std::string>{"config.json", "src", "thesis.txt"}));
  EXPECT_EQ(slurp(dir.path() / "U/thesis.txt"), "chapter 1\n");
}

TEST_F(Cli, OverwriteRefusesAndListsFilesTheCommandDidNotWrite) {
  ASSERT_EQ(run("run --scene box -o R" + std::string(kShort)).rc, 0);
  write("R/NOTES.txt", "my notes\n");
  write("R/photos/a.jpg", "jpeg");
  const Result r = run("run --scene box -o R --overwrite" + std::string(kShort));
  EXPECT_REFUSED(r, "NOTES.txt, photos/");
  EXPECT_EQ(slurp(dir.path() / "R/NOTES.txt"), "my notes\n");
  EXPECT_TRUE(fs::exists(dir.path() / "R/metrics.json"));  // nothing removed
  fs::remove(dir.path() / "R/NOTES.txt");
  fs::remove_all(dir.path() / "R/photos");
  EXPECT_EQ(run("run --scene box -o R --overwrite" + std::string(kShort)).rc, 0);

  // A scene directory likewise.
  fs::copy(dir.path() / "box", dir.path() / "S", fs::copy_options::recursive);
  write("S/NOTES.txt", "where I scanned it\n");
  const Result s =
      run("scene add-prop --scene box --prop " + dir.str("box/mesh.ply") + " --size 0.2 --at \"2 2 0\" -o S --overwrite");
  EXPECT_REFUSED(s, "NOTES.txt");
  EXPECT_EQ(slurp(dir.path() / "S/NOTES.txt"), "where I scanned it\n");
}

TEST_F(Cli, EveryOutputDirectoryFollowsTheRunRule) {
  // render: the user's rgb.png survives; a render directory of ours is replaced with --overwrite.
  write("mine/rgb.png", "my picture");
  EXPECT_REFUSED(run("render --scene box -o mine"), "not a render directory");
  EXPECT_REFUSED(run("render --scene box -o mine --overwrite"), "not a render directory");
  EXPECT_EQ(slurp(dir.path() / "mine/rgb.png"), "my picture");
  ASSERT_EQ(run("render --scene box -o ren").rc, 0);
  EXPECT_REFUSED(run("render --scene box -o ren"), "--overwrite");
  EXPECT_EQ(run("render --scene box -o ren --overwrite").rc, 0);
  // detect, report, eval --render-dir.
  write("dmine/detections.jsonl", "mine\n");
  EXPECT_REFUSED(run("detect --scene box -o dmine"), "not a detect directory");
  EXPECT_EQ(slurp(dir.path() / "dmine/detections.jsonl"), "mine\n");
  ASSERT_EQ(run("detect --scene box -o det").rc, 0);
  EXPECT_REFUSED(run("detect --scene box -o det"), "--overwrite");
  EXPECT_EQ(run("detect --scene box -o det --overwrite").rc, 0);
  write("rmine/index.html", "<p>mine</p>");
  write("res/x", "");
  EXPECT_EQ(run("report res -o rmine").rc, 1);
  EXPECT_EQ(slurp(dir.path() / "rmine/index.html"), "<p>mine</p>");
  ASSERT_EQ(run("run --scene box -o R --set save_maps=true" + std::string(kShort)).rc, 0);
  write("vmine/view_0.png", "mine");
  write("eval.yaml", "eval: {gt_points: 3000, gt_density_per_m2: 0, render_views: 1}\n");
  EXPECT_REFUSED(run("eval --scene box --map R/map_f6.ply --config eval.yaml --render-dir vmine"),
                 "not an eval-render directory");
  EXPECT_EQ(slurp(dir.path() / "vmine/view_0.png"), "mine");
  // A file output: the user's text survives, --overwrite replaces it, missing parents are made.
  write("notes.txt", "mine\n");
  EXPECT_REFUSED(run("grid build --scene box -o notes.txt"), "--overwrite");
  EXPECT_EQ(slurp(dir.path() / "notes.txt"), "mine\n");
  EXPECT_EQ(run("grid build --scene box -o notes.txt --overwrite").rc, 0);
  EXPECT_EQ(run("grid build --scene box -o deep/missing/path/g.grid").rc, 0);
  EXPECT_TRUE(fs::exists(dir.path() / "deep/missing/path/g.grid"));
}

// --- meshes ------------------------------------------------------------------------------------

TEST_F(Cli, AnOffFileDeclaringMoreThanItHoldsIsRefusedBeforeAllocating) {
  write("huge.off", "OFF\n1000000000 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n");
  const Result r = run("scene import mesh --file huge.off -o H", 30);
  EXPECT_REFUSED(r, "declares 1000000000 vertices");
  EXPECT_FALSE(fs::exists(dir.path() / "H"));
  write("idx.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 99\n");
  EXPECT_REFUSED(run("scene import mesh --file idx.off -o H", 30), "idx.off: line 6: face 0 has vertex index 99");
  write("ok.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n");
  EXPECT_EQ(run("scene import mesh --file ok.off -o H", 30).rc, 0);
}

TEST_F(Cli, AnUnlabelledMeshRunsOccamViewWithTheSegmentsDetector) {
  // The box room's mesh without its object table: one structural instance, nothing for a
  // detector of classes; segments finds the cube from depth alone.
  ASSERT_EQ(run("scene import mesh --file box/mesh.ply -o U", 30).rc, 0);
  // Started where the box scene starts, looking at the cube (the import starts at the centre).
  auto u = nlohmann::json::parse(slurp(dir.path() / "U/scene.json"));
  u["start_pose"] = nlohmann::json::parse(slurp(dir.path() / "box/scene.json"))["start_pose"];
  write("U/scene.json", u.dump(1));
  const Result r = run("run --scene U --method occamview --set detector.type=segments -o R" + std::string(kShort));
  ASSERT_EQ(r.rc, 0) << r.err;
  const std::string planning = slurp(dir.path() / "R/planning.jsonl");
  EXPECT_NE(planning.find("\"objects\":1,"), std::string::npos) << planning;
  const auto objects = nlohmann::json::parse(slurp(dir.path() / "R/objects.json"));
  ASSERT_FALSE(objects["objects"].empty()) << objects.dump();
  EXPECT_EQ(objects["objects"][0]["label"], "object");
}

TEST_F(Cli, DetectRunReplaysTheEpisodesMemoryAndScoresIt) {
  // An episode with the segments detector and confirmation; detect --run rebuilds its memory from
  // its detection frames (the same objects as objects.json) and matches the cube.
  const Result r =
      run("run --scene box --method occamview --set detector.type=segments --set memory.confirm_views=2"
          " --set memory.associate=any -o R" +
          std::string(kShort));
  ASSERT_EQ(r.rc, 0) << r.err;
  const Result d = run("detect --run R --gt-vocabulary all -o D");
  ASSERT_EQ(d.rc, 0) << d.err;
  const auto score = nlohmann::json::parse(slurp(dir.path() / "D/memory_score.json"));
  const auto objects = nlohmann::json::parse(slurp(dir.path() / "R/objects.json"));
  EXPECT_EQ(score["objects"], objects["objects"].size()) << score.dump();
  EXPECT_EQ(score["detection_frames"], objects["detections_run"]);
  EXPECT_EQ(score["visible_instances"], 1);
  EXPECT_EQ(score["matched"], 1) << score.dump();
  // Not a run directory: said, and nothing written.
  EXPECT_REFUSED(run("detect --run box -o D2"), "config.json");
  EXPECT_FALSE(fs::exists(dir.path() / "D2"));
}

TEST_F(Cli, AnObjWithNanVerticesNamesTheUsersFile) {
  write("n.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nv NaN 0 0\nf 1 2 3\nf 1 2 4\n");
  const Result r = run("scene import mesh --file n.obj -o H", 30);
  EXPECT_REFUSED(r, "n.obj: vertex 3 is not finite");
  EXPECT_EQ(r.err.find("occamview-import-"), std::string::npos) << r.err;
}

TEST_F(Cli, ASceneMeshFarFromTheOriginOrWithoutAreaNamesMeshPly) {
  fs::copy(dir.path() / "box", dir.path() / "far", fs::copy_options::recursive);
  write("far/mesh.ply",
        "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
        "element face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1e30 0 0\n0 1 0\n3 0 1 2\n");
  EXPECT_REFUSED(run("run --scene far -o R" + std::string(kShort)), "far/mesh.ply: vertex 1 lies");
  write("far/mesh.ply",
        "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
        "element face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n2 0 0\n3 0 1 2\n");
  EXPECT_REFUSED(run("run --scene far -o R" + std::string(kShort)), "far/mesh.ply: the mesh has no area");
  EXPECT_FALSE(fs::exists(dir.path() / "R"));
}

// --- logs, budgets, values ---------------------------------------------------------------------

TEST_F(Cli, CompareRefusesAPlanningLogCutMidLineAndRunsWithoutACommonBudget) {
  ASSERT_EQ(run("run --scene box -o A" + std::string(kShort)).rc, 0);
  ASSERT_EQ(run("run --scene box -o B --method occamview" + std::string(kShort)).rc, 0);
  EXPECT_EQ(run("compare A B").rc, 0);
  const std::string log = slurp(dir.path() / "B/planning.jsonl");
  ASSERT_GT(log.size(), 20u);
  std::ofstream(dir.path() / "B/planning.jsonl") << log.substr(0, log.size() - 10);  // the last line cut
  EXPECT_REFUSED(run("compare A B"), "planning.jsonl: line ");
  ASSERT_EQ(run("run --scene box -o C --budgets 5 --set eval.gt_points=3000 --set eval.gt_density_per_m2=0 -q").rc, 0);
  EXPECT_REFUSED(run("compare A C"), "no budget in common");
}

TEST_F(Cli, BudgetsAreBoundedAndHaveOneSource) {
  EXPECT_REFUSED(run("run --scene box -o R --set 'budgets=[2147483647]'", 30), "more than 100000 frames");
  EXPECT_REFUSED(run("run --scene box -o R --budgets 5 --set 'budgets=[7]'", 30), "--budgets and --set budgets");
  EXPECT_REFUSED(run("run --scene box -o R --method geometric --set method=occamview", 30), "--method and --set method");
  EXPECT_FALSE(fs::exists(dir.path() / "R"));
}

TEST_F(Cli, AHugeValueIsCutInTheMessage) {
  const std::string huge(100000, 'x');
  write("huge.yaml", "method: \"" + huge + "\"\n");
  const Result r = run("run --scene box -o R --config huge.yaml", 30);
  EXPECT_REFUSED(r, "(100000 characters)");
  EXPECT_LT(r.err.size(), 2000u);
}

TEST_F(Cli, DetectWithARejectedModelLeavesNoOutputDirectory) {
  write("bad.onnx", "not a model");
  const Result r = run("detect --scene box -o D --set detector.type=yolox --set detector.model=bad.onnx", 30);
  EXPECT_EQ(r.rc, 1) << r.err;
  EXPECT_FALSE(fs::exists(dir.path() / "D"));
}

TEST_F(Cli, SelectRefusesADumpOfAnUnknownMethod) {
  ASSERT_EQ(run("run --scene box -o R --method occamview --dump-planning dumps" + std::string(kShort)).rc, 0);
  std::string dump;
  for (const auto& e : fs::directory_iterator(dir.path() / "dumps")) dump = e.path().string();
  ASSERT_FALSE(dump.empty());
  auto j = nlohmann::json::parse(slurp(dump));
  j["method"] = "nosuch";
  std::ofstream(dir.path() / "nosuch.json") << j.dump();
  EXPECT_REFUSED(run("select --dump nosuch.json"), "method: 'nosuch' is not a known selector");
}

// --- two sweeps into one directory -------------------------------------------------------------

TEST_F(Cli, ASweepLeavesAnEpisodeWhoseLockIsHeldAndSaysWhoHoldsIt) {
  write("p.yaml", "name: p\nscenes: [{name: box, dir: " + scene +
                      "}]\nbudgets: [6]\nseeds: [0]\nconfig: {eval: {gt_density_per_m2: 0, gt_points: 3000, render_views: 1}}\n"
                      "methods: [{name: g, config: {method: geometric}}]\n");
  const fs::path ep = dir.path() / "res/episodes/box/g/s0";
  fs::create_directories(ep.parent_path());
  const int fd = ::open((ep.string() + ".lock").c_str(), O_RDWR | O_CREAT, 0644);
  ASSERT_GE(fd, 0);
  const std::string who = "pid 4242 on testhost since 0 (Unix time)\n";
  ASSERT_EQ(::write(fd, who.data(), who.size()), static_cast<ssize_t>(who.size()));
  ASSERT_EQ(::flock(fd, LOCK_EX | LOCK_NB), 0);
  const Result held = run("sweep p.yaml -o res -q");
  EXPECT_EQ(held.rc, 0) << held.err;
  EXPECT_NE(held.err.find("pid 4242 on testhost"), std::string::npos) << held.err;
  EXPECT_FALSE(fs::exists(ep));
  EXPECT_FALSE(fs::exists(ep.string() + ".partial"));
  ::close(fd);  // the other sweep has gone: a rerun takes the episode
  const Result resumed = run("sweep p.yaml -o res -q");
  EXPECT_EQ(resumed.rc, 0) << resumed.err;
  EXPECT_TRUE(fs::exists(ep / "metrics.json"));
  EXPECT_FALSE(fs::exists(ep.string() + ".lock"));
}

// --- sweep --jobs ----------------------------------------------------------------------------

TEST_F(Cli, SweepJobsAreShardsOfOneSweepWithItsResults) {
  write("p.yaml",
        "name: p\nscenes: [{name: box, dir: " + scene +
            "}]\nbudgets: [6]\nseeds: [0, 1]\nconfig: {eval: {gt_density_per_m2: 0, gt_points: 3000, "
            "render_views: 1}}\nmethods: [{name: g, config: {method: geometric}}, {name: r, config: {method: random}}]\n");
  const Result one = run("sweep p.yaml -o one -q --threads 1");
  ASSERT_EQ(one.rc, 0) << one.err;
  const Result jobs = run("sweep p.yaml -o jobs -q --jobs 3");
  ASSERT_EQ(jobs.rc, 0) << jobs.err;
  // Three jobs of shard 0/1: shards 0/3, 1/3 and 2/3, each saying so.
  for (const char* shard : {"shard 0/3", "shard 1/3", "shard 2/3"})
    EXPECT_NE(jobs.out.find(shard), std::string::npos) << jobs.out;
  for (const char* m : {"g", "r"}) {
    for (const char* seed : {"s0", "s1"}) {
      const fs::path rel = fs::path("episodes/box") / m / seed / "metrics.json";
      ASSERT_TRUE(fs::exists(dir.path() / "jobs" / rel)) << rel;
      EXPECT_EQ(slurp(dir.path() / "jobs" / rel), slurp(dir.path() / "one" / rel)) << rel;
    }
  }
  // A rerun finds everything finished; a job that fails makes the sweep fail.
  const Result again = run("sweep p.yaml -o jobs -q --jobs 2");
  EXPECT_EQ(again.rc, 0) << again.err;
  EXPECT_NE(again.out.find("already finished"), std::string::npos) << again.out;
  write("bad.yaml", "name: bad\nscenes: [{name: box, dir: " + scene +
                        "}]\nbudgets: [6]\nseeds: [0, 1]\nconfig: {eval: {gt_density_per_m2: 0, gt_points: 3000}, "
                        "mapper: {iterations: -1}}\nmethods: [{name: g, config: {method: geometric}}]\n");
  const Result bad = run("sweep bad.yaml -o badres -q --jobs 2");
  EXPECT_NE(bad.rc, 0) << bad.err;
  EXPECT_NE(bad.err.find("occamview: error: "), std::string::npos) << bad.err;
}

// --- the evaluation cache --------------------------------------------------------------------

std::vector<std::string> cacheEntries(const fs::path& d) {
  std::vector<std::string> names;
  if (fs::is_directory(d))
    for (const auto& e : fs::directory_iterator(d)) names.push_back(e.path().filename().string());
  return names;
}

TEST_F(Cli, RunsShareTheEvaluationCacheAndGiveTheResultsOfNoCache) {
  const Result none = run("run --scene box -o R0 --no-cache" + std::string(kShort));
  ASSERT_EQ(none.rc, 0) << none.err;
  EXPECT_TRUE(cacheEntries(dir.path() / "xdg-cache").empty()) << "--no-cache writes no cache";
  for (const char* out : {"R1", "R2"}) {
    const Result r = run("run --scene box -o " + std::string(out) + kShort);
    ASSERT_EQ(r.rc, 0) << r.err;
    EXPECT_EQ(slurp(dir.path() / out / "metrics.json"), slurp(dir.path() / "R0/metrics.json"));
    EXPECT_EQ(slurp(dir.path() / out / "trajectory.txt"), slurp(dir.path() / "R0/trajectory.txt"));
  }
  auto outcome = [&](const char* run_dir) {
    return nlohmann::json::parse(slurp(dir.path() / run_dir / "timings.json"))["eval_cache"].get<std::string>();
  };
  EXPECT_EQ(outcome("R0"), "off");
  EXPECT_EQ(outcome("R1"), "miss");
  EXPECT_EQ(outcome("R2"), "hit");
  EXPECT_EQ(cacheEntries(dir.path() / "xdg-cache/occamview").size(), 1u);
}

TEST_F(Cli, TwoProcessesFillOneCacheEntryAtOnce) {
  ASSERT_EQ(run("run --scene box -o R --no-cache" + std::string(kShort)).rc, 0);
  const std::string eval = std::string(OCCAMVIEW_CLI) + " eval --scene box --map R/map_f6.ply ";
  const Result reference = run("eval --scene box --map R/map_f6.ply --no-cache -o ref.json");
  ASSERT_EQ(reference.rc, 0) << reference.err;
  // Both start with an empty cache, both compute, both rename a complete entry into place.
  const std::string both = "cd " + dir.str() + " && timeout -s KILL 300 sh -c '" + eval + "--cache-dir C -o a.json & " + eval +
                           "--cache-dir C -o b.json & wait' > /dev/null < /dev/null";
  ASSERT_EQ(std::system(both.c_str()), 0);
  EXPECT_EQ(slurp(dir.path() / "a.json"), slurp(dir.path() / "ref.json"));
  EXPECT_EQ(slurp(dir.path() / "b.json"), slurp(dir.path() / "ref.json"));
  const auto names = cacheEntries(dir.path() / "C");
  ASSERT_EQ(names.size(), 1u) << "one entry and no temporary file";
  EXPECT_EQ(names[0].rfind("eval-", 0), 0u);
  // The entry they wrote is whole: a third process hits it and agrees.
  const Result third = run("eval --scene box --map R/map_f6.ply --cache-dir C -o c.json");
  ASSERT_EQ(third.rc, 0) << third.err;
  EXPECT_EQ(slurp(dir.path() / "c.json"), slurp(dir.path() / "ref.json"));
}

TEST_F(Cli, AChangedSceneFileInvalidatesItsEntry) {
  ASSERT_EQ(run("run --scene box -o R1 --cache-dir C" + std::string(kShort)).rc, 0);
  // The same room with its box moved: another mesh.ply, another entry.
  Scene s = makeBoxRoom(BoxRoomConfig{Vec3f(5.f, 4.f, 2.5f), true, Vec3f(2.5f, 1.5f, 0.f), 0.6f});
  s.start_T_W_C = lookAt(Vec3f(1.0f, 1.0f, 1.4f), (Vec3f(3.3f, 1.8f, 0.3f) - Vec3f(1.0f, 1.0f, 1.4f)).normalized());
  writeSceneDir(s, dir.str("box"), true);
  ASSERT_EQ(run("run --scene box -o R2 --cache-dir C" + std::string(kShort)).rc, 0);
  EXPECT_EQ(nlohmann::json::parse(slurp(dir.path() / "R2/timings.json"))["eval_cache"], "miss");
  EXPECT_EQ(cacheEntries(dir.path() / "C").size(), 2u);
  const Result fresh = run("run --scene box -o R3 --no-cache" + std::string(kShort));
  ASSERT_EQ(fresh.rc, 0) << fresh.err;
  EXPECT_EQ(slurp(dir.path() / "R2/metrics.json"), slurp(dir.path() / "R3/metrics.json"));
}

}  // namespace
}  // namespace occamview
