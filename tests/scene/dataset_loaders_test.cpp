// Replica / MP3D loaders on small files written here in the data sets' exact binary layouts
// (docs/backbone.md §8), and generic meshes through assimp.

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "occamview/core/error.h"
#include "occamview/scene/dataset_loaders.h"
#include "occamview/core/ply_io.h"
#include "test_utils.h"

using namespace occamview;
namespace fs = std::filesystem;

namespace {

PlyProperty scalar(const std::string& n, PlyType t, std::vector<double> v) {
  PlyProperty p{n, t};
  p.values = std::move(v);
  return p;
}

// Two unit quads side by side in the z = 0 plane (x in [0,1] and [1,2]).
struct QuadFixture {
  std::vector<double> x{0, 1, 1, 0, 2, 2}, y{0, 0, 1, 1, 0, 1}, z{0, 0, 0, 0, 0, 0};
  PlyProperty faces() const {
    PlyProperty l{"vertex_indices", PlyType::kInt32, true, PlyType::kUint8};
    l.values = {0, 1, 2, 3, 1, 4, 5, 2};
    l.list_offsets = {0, 4, 8};
    return l;
  }
};

void writeReplica(const fs::path& dir, PlyType object_id_type) {
  fs::create_directories(dir / "habitat");
  QuadFixture q;
  {  // mesh.ply: float x,y,z, nx,ny,nz, uchar rgba; quads
    PlyData d;
    PlyElement v{"vertex", 6, {}};
    v.properties = {scalar("x", PlyType::kFloat32, q.x), scalar("y", PlyType::kFloat32, q.y),
                    scalar("z", PlyType::kFloat32, q.z),
                    scalar("nx", PlyType::kFloat32, std::vector<double>(6, 0)),
                    scalar("ny", PlyType::kFloat32, std::vector<double>(6, 0)),
                    scalar("nz", PlyType::kFloat32, std::vector<double>(6, 1)),
                    scalar("red", PlyType::kUint8, {10, 20, 30, 40, 50, 60}),
                    scalar("green", PlyType::kUint8, std::vector<double>(6, 7)),
                    scalar("blue", PlyType::kUint8, std::vector<double>(6, 8)),
                    scalar("alpha", PlyType::kUint8, std::vector<double>(6, 255))};
    PlyElement f{"face", 2, {q.faces()}};
    d.elements = {v, f};
    writePly((dir / "mesh.ply").string(), d);
  }
  {  // habitat/mesh_semantic.ply: float x,y,z, uchar rgb; quads + per-face object_id
    PlyData d;
    PlyElement v{"vertex", 6, {}};
    v.properties = {scalar("x", PlyType::kFloat32, q.x), scalar("y", PlyType::kFloat32, q.y),
                    scalar("z", PlyType::kFloat32, q.z),
                    scalar("red", PlyType::kUint8, std::vector<double>(6, 1)),
                    scalar("green", PlyType::kUint8, std::vector<double>(6, 2)),
                    scalar("blue", PlyType::kUint8, std::vector<double>(6, 3))};
    PlyElement f{"face", 2, {q.faces(), scalar("object_id", object_id_type, {7, 3})}};
    d.elements = {v, f};
    writePly((dir / "habitat" / "mesh_semantic.ply").string(), d);
  }
  nlohmann::json info{
      {"classes", {{{"id", 1}, {"name", "chair"}}, {{"id", 2}, {"name", "wall"}}}},
      {"objects",
       {{{"id", 3}, {"class_id", 1},
         {"oriented_bbox", {{"abb", {{"center", {0, 0, 0}}, {"sizes", {1, 1, 1}}}},
                            {"orientation", {{"rotation", {0, 0, 0, 1}}, {"translation", {0, 0, 0}}}}}}},
        {{"id", 7}, {"class_id", 2}}}},
      {"id_to_label", {-1, -1, -1, 1, -1, -1, -1, 2}}};
  std::ofstream(dir / "habitat" / "info_semantic.json") << info.dump();
}

}  // namespace

TEST(Replica, LoadsIdsClassesAndColours) {
  for (PlyType t : {PlyType::kUint16, PlyType::kInt32}) {
    test::TempDir tmp;
    writeReplica(tmp.path() / "room0", t);
    const Scene s = loadReplica(tmp.str("room0"));
    ASSERT_EQ(s.mesh.numTriangles(), 4u);  // two quads → four triangles
    ASSERT_EQ(s.objects.size(), 2u);
    // Instances renumbered by increasing Replica id: 3 → 0 (chair), 7 → 1 (wall).
    EXPECT_EQ(s.objects[0].class_name, "chair");
    EXPECT_FALSE(s.objects[0].structural);
    EXPECT_EQ(s.objects[0].source_name, "replica:3");
    EXPECT_EQ(s.objects[1].class_name, "wall");
    EXPECT_TRUE(s.objects[1].structural);
    // Both triangles of the first quad keep its id (7 → instance 1).
    EXPECT_EQ(s.mesh.face_instance, (std::vector<std::int32_t>{1, 1, 0, 0}));
    EXPECT_EQ(s.mesh.triangles[0], (std::array<std::uint32_t, 3>{0, 1, 2}));
    EXPECT_EQ(s.mesh.triangles[1], (std::array<std::uint32_t, 3>{0, 2, 3}));
    ASSERT_EQ(s.mesh.vertex_colors.size(), 6u);  // colours from mesh.ply
    EXPECT_EQ(s.mesh.vertex_colors[4][0], 50);
    EXPECT_TRUE(s.objects[0].aabb_W.min.isApprox(Vec3f(1, 0, 0)));
  }
}

TEST(Replica, MissingFilesAreNamed) {
  test::TempDir tmp;
  writeReplica(tmp.path() / "r", PlyType::kUint16);
  fs::remove(tmp.path() / "r" / "habitat" / "info_semantic.json");
  try {
    loadReplica(tmp.str("r"));
    FAIL();
  } catch (const IoError& e) {
    EXPECT_NE(std::string(e.what()).find("info_semantic.json"), std::string::npos);
  }
}

TEST(Mp3d, LoadsIdsThroughTheHouseFile) {
  test::TempDir tmp;
  QuadFixture q;
  PlyData d;
  PlyElement v{"vertex", 6, {}};
  v.properties = {scalar("x", PlyType::kFloat32, q.x), scalar("y", PlyType::kFloat32, q.y),
                  scalar("z", PlyType::kFloat32, q.z),
                  scalar("red", PlyType::kUint8, std::vector<double>(6, 9)),
                  scalar("green", PlyType::kUint8, std::vector<double>(6, 9)),
                  scalar("blue", PlyType::kUint8, std::vector<double>(6, 9))};
  PlyProperty l{"vertex_indices", PlyType::kInt32, true, PlyType::kUint8};
  l.values = {0, 1, 2, 0, 2, 3, 1, 4, 5};
  l.list_offsets = {0, 3, 6, 9};
  PlyElement f{"face", 3, {l, scalar("object_id", PlyType::kInt32, {0, 1, -1})}};
  d.elements = {v, f};
  writePly(tmp.str("abc_semantic.ply"), d);
  std::ofstream(tmp.str("abc.house"))
      << "ASCII 1.1\nH name 0 0 0\n"
         "C 0 12 kitchen#chair 3 chair 0 0 0 0 0\n"
         "C 1 4 wall 1 wall 0 0 0 0 0\n"
         "O 0 0 0 0.5 0.5 0 1 0 0 0 1 0 0.5 0.5 0.1 0 0 0 0 0 0 0 0\n"
         "O 1 0 1 0.5 0.5 0 1 0 0 0 1 0 0.5 0.5 0.1 0 0 0 0 0 0 0 0\n";
  const Scene s = loadMp3d(tmp.str(), "abc");
  ASSERT_EQ(s.objects.size(), 3u);  // -1, 0, 1
  EXPECT_EQ(s.objects[0].class_name, "unlabeled");
  EXPECT_TRUE(s.objects[0].structural);
  EXPECT_EQ(s.objects[1].class_name, "chair");
  EXPECT_FALSE(s.objects[1].structural);
  EXPECT_EQ(s.objects[2].class_name, "wall");
  EXPECT_EQ(s.mesh.face_instance, (std::vector<std::int32_t>{1, 2, 0}));
  EXPECT_THROW(loadMp3d(tmp.str(), "nope"), IoError);
  std::ofstream(tmp.str("bad.house")) << "BINARY\n";
  fs::copy_file(tmp.str("abc_semantic.ply"), tmp.str("bad_semantic.ply"));
  EXPECT_THROW(loadMp3d(tmp.str(), "bad"), FormatError);
}

TEST(GenericMesh, ObjThroughAssimpAndPropPlacement) {
  test::TempDir tmp;
  std::ofstream(tmp.str("t.obj")) << "v 0 0 0\nv 2 0 0\nv 2 0 1\nv 0 0 1\nf 1 2 3 4\n";
  const Mesh m = loadMeshFile(tmp.str("t.obj"));
  EXPECT_EQ(m.numTriangles(), 2u);
  EXPECT_NEAR(m.area(), 2.0, 1e-6);
  Scene s = sceneFromMesh(m, "t", tmp.str("t.obj"));
  EXPECT_EQ(s.objects.size(), 1u);
  EXPECT_TRUE(s.objects[0].structural);
  PropPlacement pl;
  pl.class_name = "plaque";
  pl.base_center_W = Vec3f(5, 5, 1);
  pl.size_m = 0.5f;
  pl.y_up = false;
  const auto id = placeProp(s, m, pl);
  EXPECT_EQ(id, 1);
  const Aabb b = s.objects[1].aabb_W;
  EXPECT_NEAR(b.size().maxCoeff(), 0.5f, 1e-5f);
  EXPECT_NEAR(b.min.z(), 1.f, 1e-5f);
  EXPECT_NEAR(b.center().x(), 5.f, 1e-5f);
  EXPECT_FALSE(s.objects[1].structural);
  EXPECT_THROW(loadMeshFile(tmp.str("none.obj")), IoError);
  std::ofstream(tmp.str("junk.ply")) << "ply\ngarbage\n";
  EXPECT_THROW(loadMeshFile(tmp.str("junk.ply")), FormatError);
}

TEST(GenericMesh, CgalBunnyIsAPlaceableProp) {
  std::string path;
  try {
    path = cgalPropPath("bunny");
  } catch (const IoError& e) {
    GTEST_SKIP() << e.what();
  }
  const Mesh bunny = loadMeshFile(path);
  EXPECT_GT(bunny.numTriangles(), 1000u);
  Mesh floor;
  floor.addQuad({-1, -1, 0}, {1, -1, 0}, {1, 1, 0}, {-1, 1, 0}, {100, 100, 100}, 0);
  Scene s = sceneFromMesh(floor, "floor", "test");
  PropPlacement pl;
  pl.class_name = "bunny";
  pl.base_center_W = Vec3f(0, 0, 0);
  pl.size_m = 0.3f;
  placeProp(s, bunny, pl);
  EXPECT_NEAR(s.objects[1].aabb_W.size().maxCoeff(), 0.3f, 1e-4f);
  EXPECT_NEAR(s.objects[1].aabb_W.min.z(), 0.f, 1e-4f);
  EXPECT_THROW(cgalPropPath("teapot"), NotFoundError);
}
