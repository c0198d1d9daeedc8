#include "occamview/scene/obj_model.h"

#include <gtest/gtest.h>

#include "occamview/core/error.h"
#include "occamview/scene/zip_archive.h"

using namespace occamview;

TEST(ObjModel, ParsesFacesMaterialsGroupsAndNegativeIndices) {
  const std::string obj =
      "# c\nmtllib a.mtl\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\n"
      "g body\nusemtl red\nf 1/1/1 2/2/2 3/3/3 4/4/4\n"
      "g sweethome3d_window_pane_1\nusemtl glass\nf -4 -3 \\\n -2\n";
  const ObjModel m = parseObj(obj, "t.obj");
  ASSERT_EQ(m.vertices.size(), 4u);
  ASSERT_EQ(m.triangles.size(), 3u);  // the quad fans into two
  EXPECT_EQ(m.material_names[m.triangle_material[0]], "red");
  EXPECT_EQ(m.material_names[m.triangle_material[2]], "glass");
  EXPECT_EQ(m.group_names[m.triangle_group[2]], "sweethome3d_window_pane_1");
  EXPECT_EQ(m.triangles[2], (std::array<std::uint32_t, 3>{0, 1, 2}));
  EXPECT_EQ(m.mtllibs, std::vector<std::string>{"a.mtl"});
}

TEST(ObjModel, BadIndicesNameTheLine) {
  try {
    parseObj("v 0 0 0\nf 1 2 3\n", "bad.obj");
    FAIL();
  } catch (const FormatError& e) {
    EXPECT_NE(std::string(e.what()).find("bad.obj:2"), std::string::npos);
  }
  EXPECT_THROW(parseObj("v 0 x 0\n", "bad.obj"), FormatError);
}

TEST(ObjModel, MtlParsing) {
  const MaterialTable t = parseMtl("newmtl a\nKd 0.5 0.25 1\nd 0.5\nnewmtl b\nTr 0.75\n");
  EXPECT_FLOAT_EQ(t.at("a").kd.y(), 0.25f);
  EXPECT_FLOAT_EQ(t.at("a").opacity, 0.5f);
  EXPECT_FLOAT_EQ(t.at("b").opacity, 0.25f);
}

TEST(JavaClass, ConstantPoolOfAHandMadeClass) {
  // magic, minor, major, count=4: Utf8 "hi", Long (two slots), Utf8 "a\0b" in modified UTF-8.
  std::string b = {'\xCA', '\xFE', '\xBA', '\xBE', 0, 0, 0, 52, 0, 5};
  b += std::string{1, 0, 2, 'h', 'i'};
  b += std::string{5, 0, 0, 0, 0, 0, 0, 0, 1};
  b += std::string{1, 0, 4, 'a', '\xC0', '\x80', 'b'};
  const auto c = javaClassUtf8Constants(b, "t.class");
  ASSERT_EQ(c.size(), 2u);
  EXPECT_EQ(c[0], "hi");
  EXPECT_EQ(c[1], std::string("a\0b", 3));
  EXPECT_THROW(javaClassUtf8Constants(b.substr(0, 14), "t.class"), FormatError);
  EXPECT_THROW(javaClassUtf8Constants("nope nope nope", "t.class"), FormatError);
}

TEST(ObjModel, NonConvexFacesAreEarClippedNotFanned) {
  // A U-shaped frame outline (8 vertices) in the z = 0 plane; a fan from vertex 0 would cover the
  // notch between x = 1 and x = 2 above y = 1.
  const std::string obj = "v 0 0 0\nv 3 0 0\nv 3 3 0\nv 2 3 0\nv 2 1 0\nv 1 1 0\nv 1 3 0\nv 0 3 0\nf 1 2 3 4 5 6 7 8\n";
  const ObjModel m = parseObj(obj, "u.obj");
  double area = 0;
  for (const auto& t : m.triangles) {
    const Vec3f a = m.vertices[t[0]], b = m.vertices[t[1]], c = m.vertices[t[2]];
    const Vec3f n = (b - a).cross(c - a);
    EXPECT_GT(n.z(), 0.f);  // winding kept
    area += 0.5 * n.norm();
    const Vec3f centroid = (a + b + c) / 3.f;
    EXPECT_FALSE(centroid.x() > 1.f && centroid.x() < 2.f && centroid.y() > 1.f) << "triangle in the notch";
  }
  EXPECT_NEAR(area, 9.0 - 2.0, 1e-5);
}
