// Sweet Home 3D importer on the real example homes of the Debian package (scripts/setup unpacks
// it). Skips with a message where the jar is absent.

#include "occamview/scene/sh3d_importer.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <numbers>
#include <random>
#include <regex>
#include <set>

#include "occamview/core/error.h"
#include "occamview/scene/zip_archive.h"
#include "occamview/sim/simulator.h"

using namespace occamview;

namespace {

class Sh3dTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    const std::string jar = Sh3dLibrary::defaultJarPath();
    if (std::filesystem::exists(jar)) lib_ = std::make_unique<Sh3dLibrary>(jar);
  }
  static void TearDownTestSuite() { lib_.reset(); }
  void SetUp() override {
    if (!lib_) GTEST_SKIP() << "Sweet Home 3D jar absent at " << Sh3dLibrary::defaultJarPath() << " (run scripts/setup)";
  }
  static std::unique_ptr<Sh3dLibrary> lib_;
};
std::unique_ptr<Sh3dLibrary> Sh3dTest::lib_;

int countXmlPieces(const std::string& xml) {
  // Elements that are pieces, counted from the raw text (groups expanded by construction).
  int n = 0;
  for (const char* tag : {"<pieceOfFurniture ", "<doorOrWindow ", "<light "}) {
    for (std::size_t p = xml.find(tag); p != std::string::npos; p = xml.find(tag, p + 1)) ++n;
  }
  return n;
}

int pieceInstances(const Scene& s) {
  int n = 0;
  for (const auto& o : s.objects) n += o.source_name.find("[eTeks#") != std::string::npos;
  return n;
}

}  // namespace

TEST_F(Sh3dTest, BuiltInMaterialTableAndCatalogue) {
  const auto& m = lib_->builtinMaterials();
  EXPECT_EQ(m.size(), 134u);
  EXPECT_NEAR(m.at("flwhite").kd.x(), 0.9837f, 1e-4f);
  EXPECT_NEAR(m.at("flwhite").kd.z(), 0.8392f, 1e-4f);
  EXPECT_NEAR(m.at("iris").kd.z(), 0.3184f, 1e-4f);
  ASSERT_NE(lib_->catalog("eTeks#armchair"), nullptr);
  EXPECT_EQ(lib_->catalog("eTeks#door")->category, "Doors and windows");
}

TEST_F(Sh3dTest, EveryExampleHomeImports) {
  const auto names = lib_->homeNames();
  EXPECT_EQ(names.size(), 9u);
  for (const auto& n : names) {
    SCOPED_TRACE(n);
    const Scene s = lib_->importHome(n);
    s.validate(n);
    EXPECT_GT(s.mesh.numTriangles(), 10000u);
    const sh3d::Home h = lib_->loadHome(n);
    // Door leaves are left out by default; every other shown piece is an instance.
    int doors = 0;
    for (const auto& p : h.pieces) {
      doors += p.visible && h.levelViewable(p.level) && lib_->pieceIsDoor(p) && !p.catalog_id.ends_with("Frame");
    }
    EXPECT_EQ(pieceInstances(s), Sh3dLibrary::countShownPieces(h) - doors);
    // Bounds hold the walls but not far beyond (no garden): under 30 m a side.
    EXPECT_LT(s.bounds_W.size().x(), 30.f);
    EXPECT_LT(s.bounds_W.size().y(), 30.f);
    EXPECT_TRUE(s.bounds_W.contains(s.start_T_W_C.translation()));
  }
}

TEST_F(Sh3dTest, PieceCountsEqualTheXml) {
  ZipArchive zip(lib_->jarPath());
  struct Expect {
    const char* home;
    int furniture_lights_doors;
  };
  for (const Expect& e : {Expect{"Studio", 36 + 7 + 5}, Expect{"2BedroomApartment", 60 + 12 + 13}}) {
    SCOPED_TRACE(e.home);
    const std::string xml = zip.read(std::string("com/eteks/sweethome3d/io/resources/examples/") + e.home + ".xml");
    const int in_xml = countXmlPieces(xml);
    EXPECT_EQ(in_xml, e.furniture_lights_doors);  // sh3d.md §8
    Sh3dImportOptions keep;
    keep.keep_door_models = true;
    const Scene s = lib_->importHome(e.home, keep);
    const sh3d::Home h = lib_->loadHome(e.home);
    int invisible = 0;
    for (const auto& p : h.pieces) invisible += !p.visible;
    EXPECT_EQ(pieceInstances(s), in_xml - invisible);
    // Every non-structural triangle belongs to an instance of a named class.
    for (std::size_t f = 0; f < s.mesh.numTriangles(); ++f) {
      const ObjectInfo& o = s.objects.at(static_cast<std::size_t>(s.mesh.face_instance[f]));
      if (!o.structural) {
        ASSERT_FALSE(o.class_name.empty());
        ASSERT_NE(o.class_name, "object");
      }
    }
  }
}

TEST_F(Sh3dTest, WashbasinLandsWhereSh3dPutsIt) {
  // sh3d.md §3 check: world (0.118, −3.458, 0) – (0.638, −2.448, 0.97) m.
  const Scene s = lib_->importHome("Studio");
  const ObjectInfo* w = nullptr;
  for (const auto& o : s.objects) {
    if (o.source_name.starts_with("Washbasin with cabinet")) w = &o;
  }
  ASSERT_NE(w, nullptr);
  EXPECT_EQ(w->class_name, "sink");
  EXPECT_LT((w->aabb_W.min - Vec3f(0.11833f, -3.4575f, 0.f)).cwiseAbs().maxCoeff(), 2e-3f);
  EXPECT_LT((w->aabb_W.max - Vec3f(0.63833f, -2.4475f, 0.97f)).cwiseAbs().maxCoeff(), 2e-3f);
}

TEST_F(Sh3dTest, DoorOpeningsAreClear) {
  for (const char* home : {"Studio", "2BedroomApartment"}) {
    SCOPED_TRACE(home);
    const Scene s = lib_->importHome(home);
    const sh3d::Home h = lib_->loadHome(home);
    Raycaster rc(s.mesh);
    int doors = 0;
    for (const auto& p : h.pieces) {
      if (!lib_->pieceIsDoor(p) || !p.visible) continue;
      ++doors;
      // Through the centre of the opening along the piece's depth axis, at 1 m.
      const Vec3f c(static_cast<float>(p.x / 100), static_cast<float>(-p.y / 100),
                    static_cast<float>((p.elevation + std::min(100.0, p.height / 2)) / 100));
      const Vec3f dir(static_cast<float>(-std::sin(p.angle)), static_cast<float>(-std::cos(p.angle)), 0.f);
      for (const float sgn : {1.f, -1.f}) {
        const RayHit hit = rc.intersect(c, sgn * dir);
        // Nothing within the wall (≤ 26 cm thick) plus 20 cm beyond either face.
        EXPECT_GT(hit.t, 0.33f) << p.name << " at (" << p.x << ", " << p.y << ") side " << sgn;
      }
    }
    EXPECT_GT(doors, 0);
  }
}

TEST_F(Sh3dTest, StoredCameraRendersSeeTheRooms) {
  const Scene s = lib_->importHome("Studio");
  ASSERT_GE(s.cameras.size(), 3u);
  Simulator sim(s);
  for (const auto& cam : s.cameras) {
    SCOPED_TRACE(cam.name);
    const Frame f = sim.render(cam.T_W_C);
    int valid = 0;
    std::set<int> instances, objects;
    double sum = 0;
    for (std::size_t i = 0; i < f.depth.size(); ++i) {
      if (f.depth.data()[i] > 0) {
        ++valid;
        sum += f.depth.data()[i];
        instances.insert(f.instance.data()[i]);
        if (!s.objects[static_cast<std::size_t>(f.instance.data()[i])].structural) objects.insert(f.instance.data()[i]);
      }
    }
    // Inside a closed home every pixel hits something, at room-scale depth, with furniture in view.
    EXPECT_GT(valid, static_cast<int>(0.99 * f.depth.size()));
    EXPECT_GT(sum / valid, 0.5);
    EXPECT_LT(sum / valid, 8.0);
    EXPECT_GE(objects.size(), 2u);
  }
}

TEST_F(Sh3dTest, CutRoomIsClosedAndHoldsOnlyItsFurniture) {
  Sh3dImportOptions opt;
  opt.room = "Bedroom";
  const Scene s = lib_->importHome("Studio", opt);
  ASSERT_EQ(s.rooms.size(), 1u);
  EXPECT_EQ(s.name, "Studio_Bedroom");
  Raycaster rc(s.mesh);
  const Vec3f o = s.start_T_W_C.translation();
  EXPECT_TRUE(s.rooms[0].containsXy(o.head<2>()));
  std::mt19937 rng(1);
  std::normal_distribution<float> N;
  Aabb grown = s.bounds_W;
  grown.min -= Vec3f::Constant(0.05f);
  grown.max += Vec3f::Constant(0.05f);
  for (int i = 0; i < 4000; ++i) {
    const Vec3f d = Vec3f(N(rng), N(rng), N(rng)).normalized();
    const RayHit h = rc.intersect(o, d);
    ASSERT_TRUE(h.hit()) << "ray " << d.transpose() << " escapes the cut room";
    ASSERT_TRUE(grown.contains(o + h.t * d));
  }
  for (const auto& obj : s.objects) {
    EXPECT_NE(obj.class_name, "door");
    EXPECT_NE(obj.class_name, "window");
    if (!obj.structural) {
      EXPECT_TRUE(s.rooms[0].containsXy(obj.aabb_W.center().head<2>())) << obj.source_name;
    }
  }
  int furniture = 0;
  for (const auto& obj : s.objects) furniture += !obj.structural;
  EXPECT_GE(furniture, 3);
}

TEST_F(Sh3dTest, RoomNamesWithAHashAreExactNames) {
  // 3BedroomApartment names its rooms "Bedroom #1" … "Bedroom #3": an exact name wins over the
  // "Name#k" form.
  Sh3dImportOptions opt;
  opt.room = "Bedroom #2";
  const Scene s = lib_->importHome("3BedroomApartment", opt);
  ASSERT_EQ(s.rooms.size(), 1u);
  EXPECT_EQ(s.rooms[0].name, "Bedroom #2");
  EXPECT_EQ(s.name, "3BedroomApartment_Bedroom__2");
  opt.room = "Bedroom #2#2";  // there is one room of that name
  EXPECT_THROW(lib_->importHome("3BedroomApartment", opt), NotFoundError);
}

TEST_F(Sh3dTest, RoundWallIsCurved) {
  const sh3d::Home h = lib_->loadHome("1BedroomApartmentWithRoundWall");
  int round = 0;
  for (const auto& w : h.walls) round += w.arc_extent.has_value();
  EXPECT_EQ(round, 1);
  const Scene s = lib_->importHome("1BedroomApartmentWithRoundWall");
  // The curved wall is many steps: far more triangles than a straight wall's 12.
  std::size_t max_wall_tris = 0;
  for (const auto& o : s.objects) {
    if (o.class_name != "wall") continue;
    std::size_t n = 0;
    for (auto id : s.mesh.face_instance) n += id == o.id;
    max_wall_tris = std::max(max_wall_tris, n);
  }
  EXPECT_GT(max_wall_tris, 100u);
}

TEST_F(Sh3dTest, BadInputIsAClearError) {
  try {
    lib_->importHome("NoSuchHome");
    FAIL();
  } catch (const NotFoundError& e) {
    EXPECT_NE(std::string(e.what()).find("Studio"), std::string::npos);  // lists the names
  }
  Sh3dImportOptions opt;
  opt.room = "Ballroom";
  EXPECT_THROW(lib_->importHome("Studio", opt), NotFoundError);
  const sh3d::Home h = sh3d::parseHomeXml(
      "<home wallHeight='250'><wall id='w' xStart='0' yStart='0' xEnd='100' yEnd='0' thickness='10'/>"
      "<pieceOfFurniture catalogId='eTeks#chair' name='Ghost' model='com/none.obj' x='10' y='10' width='1' depth='1' "
      "height='1'/></home>",
      "ghost.xml");
  try {
    lib_->importHome(h, "ghost.xml");
    FAIL();
  } catch (const NotFoundError& e) {
    EXPECT_NE(std::string(e.what()).find("com/none.obj"), std::string::npos);
  }
  EXPECT_THROW(Sh3dLibrary("/nonexistent/sweethome3d.jar"), IoError);
}

namespace {
// One vocabulary: every piece of the nine homes gets a lower-case natural-language class (words of
// letters), never a catalogue id ("bedsideTable", "bed140x190") — what detector queries, the COCO
// mapping and per-class metrics all read.
TEST_F(Sh3dTest, EveryPieceOfTheNineHomesHasANaturalLanguageClass) {
  const std::regex natural("[a-z]+( [a-z]+)*");
  std::set<std::string> classes;
  int homes = 0;
  for (const auto& name : lib_->homeNames()) {
    const sh3d::Home home = lib_->loadHome(name);
    ++homes;
    for (const auto& p : home.pieces) {
      const std::string c = lib_->pieceClass(p);
      EXPECT_TRUE(std::regex_match(c, natural)) << name << ": " << p.catalog_id << " '" << p.name << "' → '" << c << "'";
      classes.insert(c);
    }
  }
  EXPECT_EQ(homes, 9);
  for (const char* expected : {"bedside table", "kitchen cabinet", "washing machine", "radiator", "bath", "desk lamp", "chair"}) {
    EXPECT_TRUE(classes.count(expected)) << expected;
  }
  for (const char* id : {"bedsideTable", "kitchenCabinet", "clothesWasher", "electricRadiator", "fittedBath", "workLamp"}) {
    EXPECT_FALSE(classes.count(id)) << id;
  }
}
}  // namespace

TEST(Sh3dClassName, CocoNamesTableAndTheIdsWords) {
  EXPECT_EQ(sh3dClassName("eTeks#sofa", ""), "couch");
  EXPECT_EQ(sh3dClassName("eTeks#bed140x190", ""), "bed");
  EXPECT_EQ(sh3dClassName("eTeks#clothesWasher", ""), "washing machine");
  EXPECT_EQ(sh3dClassName("eTeks#kitchenCabinet", ""), "kitchen cabinet");
  EXPECT_EQ(sh3dClassName("Contributions#roundCoffeeTable2", ""), "round coffee table");
  EXPECT_EQ(sh3dClassName("", "Bedside table"), "bedside table");
  EXPECT_EQ(sh3dClassName("", "Shelf_2"), "shelf");
  EXPECT_EQ(sh3dClassName("", "42"), "object");
}

// Staircases cut their outline out of the floors and ceilings they cross, so a whole multi-storey
// home is one space: straight up through the middle of each cut-out, from just under the slab it
// crosses, no floor or ceiling is hit for 0.4 m. A cut room stays closed (no hole).
TEST_F(Sh3dTest, StaircasesCutTheFloorsAndCeilingsTheyCross) {
  int holes = 0;
  for (const char* home : {"3BedroomHouseWithAttic", "2BedroomHouseWithBasement", "3BedroomHouseWithMezzanine"}) {
    SCOPED_TRACE(home);
    const sh3d::Home h = lib_->loadHome(home);
    const Scene s = lib_->importHome(home);
    Raycaster rc(s.mesh);
    for (const auto& p : h.pieces) {
      if (p.staircase_cut_out.empty() || !p.visible || !h.levelViewable(p.level)) continue;
      const double bottom = h.levelElevation(p.level) + p.elevation, top = bottom + p.height;
      for (const auto& l : h.levels) {
        if (!(bottom < l.elevation && l.elevation <= top) || !l.viewable) continue;
        ++holes;
        // The cut-out's centre is the footprint's centre for these rectangles.
        const Vec3f from(static_cast<float>(p.x / 100), static_cast<float>(-p.y / 100),
                         static_cast<float>((l.elevation - l.floor_thickness) / 100 - 0.2));
        // Every surface within 0.6 m above (the first hit, then on past it).
        float t0 = 0.f;
        for (int k = 0; k < 8; ++k) {
          const RayHit hit = rc.intersect(from, Vec3f(0.f, 0.f, 1.f), t0, 0.6f);
          if (!hit.hit()) break;
          const std::string& cls =
              s.objects[static_cast<std::size_t>(s.mesh.face_instance[static_cast<std::size_t>(hit.triangle)])].class_name;
          EXPECT_TRUE(cls != "floor" && cls != "ceiling")
              << p.name << " under level " << l.name << ": " << cls << " at " << hit.t << " m";
          t0 = hit.t + 1e-4f;
        }
      }
    }
  }
  EXPECT_GE(holes, 3);
  // The mesh is still valid and a single room keeps its ceiling whole.
  Sh3dImportOptions one;
  one.room = "Bedroom #1";
  const Scene room = lib_->importHome("3BedroomHouseWithAttic", one);
  EXPECT_NO_THROW(room.mesh.validate("room"));
}
