#include "occamview/scene/scene_io.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <random>

#include "occamview/core/error.h"
#include "occamview/scene/primitives.h"
#include "test_utils.h"

using namespace occamview;
namespace fs = std::filesystem;

namespace {
void expectSameScene(const Scene& a, const Scene& b) {
  EXPECT_EQ(a.name, b.name);
  EXPECT_EQ(a.mesh.positions_W, b.mesh.positions_W);
  EXPECT_EQ(a.mesh.triangles, b.mesh.triangles);
  EXPECT_EQ(a.mesh.face_colors, b.mesh.face_colors);
  EXPECT_EQ(a.mesh.face_instance, b.mesh.face_instance);
  EXPECT_EQ(a.mesh.vertex_colors, b.mesh.vertex_colors);
  ASSERT_EQ(a.objects.size(), b.objects.size());
  for (std::size_t i = 0; i < a.objects.size(); ++i) {
    EXPECT_EQ(a.objects[i].class_name, b.objects[i].class_name);
    EXPECT_EQ(a.objects[i].structural, b.objects[i].structural);
    EXPECT_EQ(a.objects[i].source_name, b.objects[i].source_name);
    EXPECT_EQ(a.objects[i].aabb_W.min, b.objects[i].aabb_W.min);
    EXPECT_EQ(a.objects[i].aabb_W.max, b.objects[i].aabb_W.max);
  }
  EXPECT_EQ(a.bounds_W.min, b.bounds_W.min);
  EXPECT_EQ(a.bounds_W.max, b.bounds_W.max);
  EXPECT_LT((a.start_T_W_C.matrix() - b.start_T_W_C.matrix()).cwiseAbs().maxCoeff(), 1e-6f);
  EXPECT_EQ(a.source, b.source);
  EXPECT_EQ(a.licence, b.licence);
  ASSERT_EQ(a.rooms.size(), b.rooms.size());
  for (std::size_t i = 0; i < a.rooms.size(); ++i) EXPECT_EQ(a.rooms[i].polygon_W, b.rooms[i].polygon_W);
}
}  // namespace

TEST(SceneIo, WriteReadIsLossless) {
  test::TempDir tmp;
  Scene s = makeBoxRoom();
  s.cameras.push_back({"cam", lookAt(Vec3f(1, 1, 1), Vec3f(1, 1, 0)), 1.2});
  std::mt19937 rng(5);
  for (auto& p : s.mesh.positions_W) p += Vec3f::Random() * 1e-3f;  // non-round floats
  writeSceneDir(s, tmp.str("scene"));
  const Scene r = readSceneDir(tmp.str("scene"));
  expectSameScene(s, r);
  ASSERT_EQ(r.cameras.size(), 1u);
  EXPECT_EQ(r.cameras[0].name, "cam");
  // Overwriting replaces the directory whole and leaves no temporaries.
  EXPECT_THROW(writeSceneDir(s, tmp.str("scene")), ConfigError);  // only when asked to
  writeSceneDir(s, tmp.str("scene"), /*overwrite=*/true);
  int entries = 0;
  for (const auto& e : fs::directory_iterator(tmp.path())) {
    (void)e;
    ++entries;
  }
  EXPECT_EQ(entries, 1);
}

TEST(SceneIo, VertexColoursSurvive) {
  test::TempDir tmp;
  Scene s = makeBoxRoom();
  s.mesh.vertex_colors.assign(s.mesh.numVertices(), Rgb8{1, 2, 3});
  writeSceneDir(s, tmp.str("s"));
  expectSameScene(s, readSceneDir(tmp.str("s")));
}

TEST(SceneIo, BadInputIsAClearErrorAndLeavesNothing) {
  test::TempDir tmp;
  EXPECT_THROW(readSceneDir(tmp.str("nope")), IoError);
  Scene s = makeBoxRoom();
  writeSceneDir(s, tmp.str("s"));
  // Truncate the mesh.
  {
    std::ifstream f(tmp.str("s/mesh.ply"), std::ios::binary);
    std::string all((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
    std::ofstream(tmp.str("s/mesh.ply"), std::ios::binary | std::ios::trunc) << all.substr(0, all.size() / 2);
  }
  try {
    readSceneDir(tmp.str("s"));
    FAIL();
  } catch (const FormatError& e) {
    EXPECT_NE(std::string(e.what()).find("mesh.ply"), std::string::npos);
  }
  // A bad field in scene.json names the file and the field.
  writeSceneDir(s, tmp.str("s"), /*overwrite=*/true);
  {
    std::ifstream f(tmp.str("s/scene.json"));
    std::string txt((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
    const auto p = txt.find("\"start_pose\"");
    ASSERT_NE(p, std::string::npos);
    txt.replace(p, 12, "\"start_posX\"");
    std::ofstream(tmp.str("s/scene.json"), std::ios::trunc) << txt;
  }
  try {
    readSceneDir(tmp.str("s"));
    FAIL();
  } catch (const FormatError& e) {
    EXPECT_NE(std::string(e.what()).find("scene.json"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("start_pose"), std::string::npos);
  }
  // An invalid scene is refused before anything is written.
  Scene bad = makeBoxRoom();
  bad.mesh.face_instance[0] = 99;
  EXPECT_THROW(writeSceneDir(bad, tmp.str("bad")), FormatError);
  EXPECT_FALSE(fs::exists(tmp.str("bad")));
  for (const auto& e : fs::directory_iterator(tmp.path())) {
    EXPECT_EQ(e.path().filename().string().find(".tmp"), std::string::npos) << e.path();
  }
}

TEST(SceneIo, WritingNeverReplacesWhatIsNotASceneDirectory) {
  test::TempDir tmp;
  const Scene s = makeBoxRoom();
  // A directory of the user's files: refused, untouched.
  fs::create_directories(tmp.path() / "mine");
  std::ofstream(tmp.str("mine/notes.txt")) << "keep me";
  for (bool overwrite : {false, true}) {
    try {
      writeSceneDir(s, tmp.str("mine"), overwrite);
      ADD_FAILURE() << "wrote over a directory of other files";
    } catch (const ConfigError& e) {
      EXPECT_NE(std::string(e.what()).find("not a scene directory"), std::string::npos) << e.what();
    }
  }
  std::ifstream in(tmp.str("mine/notes.txt"));
  std::string text;
  std::getline(in, text);
  EXPECT_EQ(text, "keep me");
  // A file: refused, untouched.
  std::ofstream(tmp.str("file.txt")) << "x";
  EXPECT_THROW(writeSceneDir(s, tmp.str("file.txt"), true), ConfigError);
  EXPECT_TRUE(fs::is_regular_file(tmp.path() / "file.txt"));
  // An empty directory is filled; a scene directory replaced only with overwrite.
  fs::create_directories(tmp.path() / "empty");
  writeSceneDir(s, tmp.str("empty"));
  EXPECT_TRUE(isSceneDir(tmp.str("empty")));
  EXPECT_THROW(writeSceneDir(s, tmp.str("empty")), ConfigError);
  EXPECT_NO_THROW(writeSceneDir(s, tmp.str("empty"), true));
  EXPECT_FALSE(isSceneDir(tmp.str("mine")));
}
