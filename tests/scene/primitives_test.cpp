#include "occamview/scene/primitives.h"

#include <gtest/gtest.h>

#include <numbers>

using namespace occamview;

TEST(Primitives, BoxRoomAreasAndLabels) {
  const Scene s = makeBoxRoom();
  s.validate("box");
  // floor + ceiling 2·12, walls 2·(4·2.5 + 3·2.5), cube 6·0.25
  EXPECT_NEAR(s.mesh.area(), 24.0 + 35.0 + 1.5, 1e-4);
  ASSERT_EQ(s.objects.size(), 7u);
  EXPECT_EQ(s.objects[6].class_name, "box");
  EXPECT_FALSE(s.objects[6].structural);
  EXPECT_TRUE(s.objects[2].structural);
  EXPECT_TRUE(s.objects[6].aabb_W.min.isApprox(Vec3f(2.5f, 1.f, 0.f)));
  EXPECT_TRUE(s.start_T_W_C.translation().isApprox(Vec3f(2.f, 1.5f, 1.5f)));
}

TEST(Primitives, SphereAreaConverges) {
  const Mesh m = makeSphere(Vec3f::Zero(), 1.f, 64, 128, {1, 1, 1});
  EXPECT_NEAR(m.area(), 4 * std::numbers::pi, 0.01);
  // Outward faces: every normal points away from the centre.
  for (const auto& t : m.triangles) {
    const Vec3f a = m.positions_W[t[0]], b = m.positions_W[t[1]], c = m.positions_W[t[2]];
    EXPECT_GT((b - a).cross(c - a).dot(a + b + c), 0.f);
  }
}

TEST(StructuralClasses, Vocabulary) {
  for (const char* c : {"wall", "floor", "ceiling", "door", "window", "stairs", "railing", "roof", "beam", "column", "Wall"}) {
    EXPECT_TRUE(isStructuralClass(c)) << c;
  }
  for (const char* c : {"chair", "bed", "couch", "tv", "potted plant"}) EXPECT_FALSE(isStructuralClass(c)) << c;
}
