// Replica / MP3D loaders on small files written here in the data sets' exact binary layouts
// (docs/backbone.md §8), and generic meshes through assimp.

#include "occamview/scene/dataset_loaders.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "occamview/core/error.h"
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
    v.properties = {scalar("x", PlyType::kFloat32, q.x),
                    scalar("y", PlyType::kFloat32, q.y),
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
    v.properties = {scalar("x", PlyType::kFloat32, q.x),
                    scalar("y", PlyType::kFloat32, q.y),
                    scalar("z", PlyType::kFloat32, q.z),
                    scalar("red", PlyType::kUint8, std::vector<double>(6, 1)),
                    scalar("green", PlyType::kUint8, std::vector<double>(6, 2)),
                    scalar("blue", PlyType::kUint8, std::vector<double>(6, 3))};
    PlyElement f{"face", 2, {q.faces(), scalar("object_id", object_id_type, {7, 3})}};
    d.elements = {v, f};
    writePly((dir / "habitat" / "mesh_semantic.ply").string(), d);
  }
  nlohmann::json info{{"classes", {{{"id", 1}, {"name", "chair"}}, {{"id", 2}, {"name", "wall"}}}},
                      {"objects",
                       {{{"id", 3},
                         {"class_id", 1},
                         {"oriented_bbox",
                          {{"abb", {{"center", {0, 0, 0}}, {"sizes", {1, 1, 1}}}},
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
  v.properties = {scalar("x", PlyType::kFloat32, q.x),
                  scalar("y", PlyType::kFloat32, q.y),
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
  std::ofstream(tmp.str("abc.house")) << "ASCII 1.1\nH name 0 0 0\n"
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

// Replica writes some triangles as quads (a, b, c, c): the zero-area half is dropped on import.
TEST(Replica, DegenerateHalvesOfQuadsAreDropped) {
  test::TempDir tmp;
  writeReplica(tmp.path() / "room0", PlyType::kInt32);
  const std::string sem = tmp.str("room0/habitat/mesh_semantic.ply");
  PlyData d = readPly(sem);
  PlyProperty& idx = d.elements[1].properties[0];
  ASSERT_TRUE(idx.is_list);
  idx.values[idx.list_offsets[0] + 3] = idx.values[idx.list_offsets[0] + 2];  // (a, b, c, d) → (a, b, c, c)
  writePly(sem, d);
  const Scene s = loadReplica(tmp.str("room0"));
  ASSERT_EQ(s.mesh.numTriangles(), 3u);
  EXPECT_EQ(s.mesh.face_instance, (std::vector<std::int32_t>{1, 0, 0}));  // ids stay with their triangles
  const auto deg = s.mesh.degenerateTriangles();
  EXPECT_EQ(std::count(deg.begin(), deg.end(), 1), 0);
  Mesh m = s.mesh;
  m.triangles.push_back({0, 1, 1});
  m.face_colors.push_back({});
  m.face_instance.push_back(0);
  EXPECT_EQ(m.removeTriangles(m.degenerateTriangles()), 1u);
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

// Malformed meshes are FormatErrors naming the file: never a crash, an abort or a hang (assimp
// crashed, asserted or spun on several of these before the PLY path went through the own reader).
TEST(GenericMesh, MalformedMeshesAreCleanErrors) {
  test::TempDir tmp;
  const std::string head = "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n";
  const std::string face_head = "element face 1\nproperty list uchar int vertex_indices\nend_header\n";
  const std::string verts = "0 0 0\n1 0 0\n0 1 0\n";
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"truncated", head + face_head + verts + "3 0 1"},
      {"index_out_of_range", head + face_head + verts + "3 0 1 7\n"},
      {"negative_index", head + face_head + verts + "3 0 -1 2\n"},
      {"count_smaller_than_data", head + face_head + verts + "3 0 1 2\n3 0 2 1\n"},
      {"count_larger_than_data",
       head + "element face 3\nproperty list uchar int vertex_indices\nend_header\n" + verts + "3 0 1 2\n"},
      {"header_cut_in_end_header", head + "element face 1\nproperty list uchar int vertex_indices\nend_hea"},
      {"huge_count",
       "ply\nformat binary_little_endian 1.0\nelement vertex 999999999999\nproperty float x\nproperty float y\n"
       "property float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n"},
      {"far_vertex", head + face_head + "0 0 0\n1 0 0\n0 1e30 0\n3 0 1 2\n"},
      {"no_area", head + face_head + "0 0 0\n1 0 0\n2 0 0\n3 0 1 2\n"},
  };
  for (const auto& [name, text] : cases) {
    const std::string path = tmp.str(name + ".ply");
    std::ofstream(path, std::ios::binary) << text;
    try {
      loadMeshFile(path);
      ADD_FAILURE() << name << ": accepted";
    } catch (const FormatError& e) {
      EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << name << ": " << e.what();
    }
  }
  // A well-formed file with the PLY paper's "vertex_index" reads.
  std::ofstream(tmp.str("ok.ply")) << head << "element face 1\nproperty list uchar int vertex_index\nend_header\n"
                                   << verts << "3 0 1 2\n";
  EXPECT_EQ(loadMeshFile(tmp.str("ok.ply")).numTriangles(), 1u);
  // Through assimp (OBJ): an index out of range and a file that is not a mesh are FormatErrors.
  std::ofstream(tmp.str("bad.obj")) << "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\n";
  EXPECT_THROW(loadMeshFile(tmp.str("bad.obj")), FormatError);
  std::ofstream(tmp.str("noise.glb"), std::ios::binary)
      << std::string("glTF\x02\0\0\0\xff\xff\xff\x7f", 12) << std::string(64, '\x7f');
  EXPECT_THROW(loadMeshFile(tmp.str("noise.glb")), FormatError);
  // A foreign import that takes too long is stopped.
  {
    std::ofstream big(tmp.str("big.obj"));
    for (int i = 0; i < 20000; ++i) big << "v " << i << " 0 0\nv " << i << " 1 0\nv " << i << " 0 1\n";
    for (int i = 0; i < 20000; ++i) big << "f " << 3 * i + 1 << " " << 3 * i + 2 << " " << 3 * i + 3 << "\n";
  }
  try {
    loadMeshFile(tmp.str("big.obj"), 1e-6);
    ADD_FAILURE() << "no timeout";
  } catch (const FormatError& e) {
    EXPECT_NE(std::string(e.what()).find("was stopped"), std::string::npos) << e.what();
  }
  EXPECT_EQ(loadMeshFile(tmp.str("big.obj")).numTriangles(), 20000u);
}

// glTF is y-up by its specification: a 1 m wide, 3 m tall, 2 m deep box in glTF axes imports
// 3 m tall along world z.
TEST(GenericMesh, UpAxisOfTheFormat) {
  test::TempDir tmp;
  std::ofstream(tmp.str("box.obj")) << "v 0 0 0\nv 1 0 0\nv 1 3 0\nv 0 3 2\nf 1 2 3\nf 1 3 4\n";
  EXPECT_EQ(upAxisOf("a.GLB"), UpAxis::kY);
  EXPECT_EQ(upAxisOf("a.obj"), UpAxis::kZ);
  const Aabb as_is = loadMeshFile(tmp.str("box.obj")).bounds();
  EXPECT_NEAR(as_is.size().y(), 3.f, 1e-5f);
  const Aabb turned = loadMeshFile(tmp.str("box.obj"), 300.0, UpAxis::kY).bounds();
  EXPECT_NEAR(turned.size().z(), 3.f, 1e-5f);
  EXPECT_NEAR(turned.size().y(), 2.f, 1e-5f);
  EXPECT_NEAR(turned.min.z(), 0.f, 1e-5f);  // +y → +z: nothing goes below the floor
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
