#include "occamview/splat/gaussian_map.h"

#include <gtest/gtest.h>

#include <random>

#include "occamview/core/error.h"
#include "occamview/core/ply_io.h"
#include "test_utils.h"

using namespace occamview;

TEST(GaussianMap, AddCompactAndThin) {
  GaussianMap m;
  for (int i = 0; i < 10; ++i) m.add(Vec3f(0.001f * i, 0, 0), -3.f, 0.f, Vec3f(0.1f * i, 0, 0));
  m.add(Vec3f(0.5f, 0, 0), -2.f, 1.f, Vec3f(1, 1, 1));
  EXPECT_EQ(m.size(), 11u);
  EXPECT_EQ(thinnedCenters(m, 0.01).size(), 2u);  // ten within one 1 cm voxel, one elsewhere
  std::vector<std::uint8_t> keep(11, 1);
  keep[0] = keep[3] = 0;
  m.compact(keep);
  EXPECT_EQ(m.size(), 9u);
  EXPECT_FLOAT_EQ(m.rgb[0], 0.1f);
  EXPECT_FLOAT_EQ(m.rgb[3 * 2], 0.4f);
  m.validate("m");
}

TEST(GaussianMap, InriaPlyRoundTripIsLosslessAndHasTheStandardLayout) {
  test::TempDir tmp;
  std::mt19937 rng(1);
  std::uniform_real_distribution<float> U(-1, 1);
  for (bool aniso : {false, true}) {
    GaussianMap m(aniso);
    for (int i = 0; i < 50; ++i)
      m.add(Vec3f(U(rng), U(rng), U(rng)), -3 + U(rng), U(rng), Vec3f(0.5f + 0.4f * U(rng), 0.5f, 0.2f));
    if (aniso) {
      for (std::size_t i = 0; i < m.size(); ++i) {
        m.log_scales[3 * i + 1] += 0.3f;
        Eigen::Vector4f q(1, 0.2f * U(rng), 0.1f, 0);
        q.normalize();
        for (int k = 0; k < 4; ++k) m.rotations[4 * i + k] = q[k];
      }
    }
    saveGaussianPly(m, tmp.str("m.ply"));
    const GaussianMap r = loadGaussianPly(tmp.str("m.ply"));
    EXPECT_EQ(r.anisotropic(), aniso);
    EXPECT_EQ(r.means, m.means);
    EXPECT_EQ(r.log_scales, m.log_scales);
    EXPECT_EQ(r.rotations, m.rotations);
    EXPECT_EQ(r.opacity_logits, m.opacity_logits);
    for (std::size_t i = 0; i < m.rgb.size(); ++i) EXPECT_NEAR(r.rgb[i], m.rgb[i], 1e-6f);
    // The layout: vertex element of 62 float properties in the Inria order.
    const PlyData d = readPly(tmp.str("m.ply"));
    ASSERT_EQ(d.elements.size(), 1u);
    ASSERT_EQ(d.elements[0].name, "vertex");
    const auto names = inriaPlyPropertyNames();
    ASSERT_EQ(names.size(), 62u);
    ASSERT_EQ(d.elements[0].properties.size(), 62u);
    const char* expect_first[] = {"x", "y", "z", "nx", "ny", "nz", "f_dc_0", "f_dc_1", "f_dc_2", "f_rest_0"};
    for (int k = 0; k < 10; ++k) EXPECT_EQ(d.elements[0].properties[k].name, expect_first[k]);
    EXPECT_EQ(d.elements[0].properties[53].name, "f_rest_44");
    EXPECT_EQ(d.elements[0].properties[54].name, "opacity");
    EXPECT_EQ(d.elements[0].properties[55].name, "scale_0");
    EXPECT_EQ(d.elements[0].properties[58].name, "rot_0");
    EXPECT_EQ(d.elements[0].properties[61].name, "rot_3");
    for (const auto& p : d.elements[0].properties) EXPECT_EQ(p.type, PlyType::kFloat32) << p.name;
  }
}

TEST(GaussianMap, ReadsMapsWithoutFRestAndRejectsBadOnes) {
  test::TempDir tmp;
  PlyData d;
  PlyElement v{"vertex", 2, {}};
  for (const char* n : {"x", "y", "z", "f_dc_0", "f_dc_1", "f_dc_2", "opacity", "scale_0", "scale_1", "scale_2", "rot_0", "rot_1",
                        "rot_2", "rot_3"}) {
    PlyProperty p{n, PlyType::kFloat32};
    p.values = {0.0, 0.0};
    if (std::string(n) == "rot_0") p.values = {1.0, 1.0};
    v.properties.push_back(p);
  }
  d.elements.push_back(v);
  writePly(tmp.str("a.ply"), d);
  const GaussianMap m = loadGaussianPly(tmp.str("a.ply"));
  EXPECT_EQ(m.size(), 2u);
  EXPECT_FALSE(m.anisotropic());
  EXPECT_NEAR(m.rgb[0], 0.5f, 1e-7f);
  d.elements[0].properties.erase(d.elements[0].properties.begin() + 6);  // no opacity
  writePly(tmp.str("b.ply"), d);
  try {
    loadGaussianPly(tmp.str("b.ply"));
    FAIL();
  } catch (const FormatError& e) {
    EXPECT_NE(std::string(e.what()).find("opacity"), std::string::npos);
  }
}
