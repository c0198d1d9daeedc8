#include "occamview/core/ply_io.h"

#include <gtest/gtest.h>

#include <fstream>

#include "occamview/core/error.h"
#include "test_utils.h"

using namespace occamview;

namespace {
std::string slurp(const std::string& p) {
  std::ifstream f(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>()};
}
}  // namespace

TEST(PlyIo, BinaryRoundTripKeepsEveryTypeAndList) {
  test::TempDir tmp;
  PlyData d;
  PlyElement v{"vertex", 3, {}};
  const PlyType types[] = {PlyType::kInt8,  PlyType::kUint8,  PlyType::kInt16,   PlyType::kUint16,
                           PlyType::kInt32, PlyType::kUint32, PlyType::kFloat32, PlyType::kFloat64};
  int k = 0;
  for (PlyType t : types) {
    PlyProperty p{"p" + std::to_string(k++), t};
    p.values = {1, 2, 100};
    v.properties.push_back(p);
  }
  v.properties[6].values = {0.5, -1.25, 3.0e5};
  v.properties[7].values = {1e-300, -2.5, 1.0 / 3.0};
  PlyElement f{"face", 2, {}};
  PlyProperty l{"vertex_indices", PlyType::kInt32, true, PlyType::kUint8};
  l.values = {0, 1, 2, 2, 1, 0, 1};
  l.list_offsets = {0, 3, 7};
  f.properties.push_back(l);
  d.elements = {v, f};
  writePly(tmp.str("a.ply"), d);
  const PlyData r = readPly(tmp.str("a.ply"));
  ASSERT_EQ(r.elements.size(), 2u);
  for (std::size_t i = 0; i < 8; ++i) {
    EXPECT_EQ(r.elements[0].properties[i].values, d.elements[0].properties[i].values) << i;
  }
  EXPECT_EQ(r.elements[1].properties[0].values, l.values);
  EXPECT_EQ(r.elements[1].properties[0].list_offsets, l.list_offsets);
}

TEST(PlyIo, ReadsAscii) {
  test::TempDir tmp;
  std::ofstream(tmp.str("a.ply")) << "ply\nformat ascii 1.0\ncomment hi\nelement vertex 2\n"
                                     "property float x\nproperty float y\nelement face 1\n"
                                     "property list uchar int vertex_indices\nend_header\n"
                                     "1 2\n3 4.5\n3 0 1 1\n";
  const PlyData r = readPly(tmp.str("a.ply"));
  EXPECT_EQ(r.require("vertex", "a").require("y", "a").values, (std::vector<double>{2, 4.5}));
  EXPECT_EQ(r.require("face", "a").properties[0].values, (std::vector<double>{0, 1, 1}));
  EXPECT_EQ(r.comments.at(0), "hi");
}

TEST(PlyIo, TruncatedAndMalformedFilesNameTheFile) {
  test::TempDir tmp;
  PlyData d;
  PlyElement v{"vertex", 100, {}};
  PlyProperty x{"x", PlyType::kFloat32};
  x.values.assign(100, 1.0);
  v.properties.push_back(x);
  d.elements.push_back(v);
  writePly(tmp.str("t.ply"), d);
  const std::string full = slurp(tmp.str("t.ply"));
  std::ofstream(tmp.str("t.ply"), std::ios::binary | std::ios::trunc) << full.substr(0, full.size() - 10);
  try {
    readPly(tmp.str("t.ply"));
    FAIL() << "truncated file accepted";
  } catch (const FormatError& e) {
    EXPECT_NE(std::string(e.what()).find("t.ply"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("truncated"), std::string::npos);
  }
  std::ofstream(tmp.str("h.ply")) << "ply\nformat ascii 1.0\nelement vertex 1\nproperty flot x\nend_header\n1\n";
  EXPECT_THROW(readPly(tmp.str("h.ply")), FormatError);
  std::ofstream(tmp.str("n.ply")) << "PLY?\n";
  EXPECT_THROW(readPly(tmp.str("n.ply")), FormatError);
  std::ofstream(tmp.str("a.ply")) << "ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\nend_header\n1\n";
  EXPECT_THROW(readPly(tmp.str("a.ply")), FormatError);
  EXPECT_THROW(readPly(tmp.str("missing.ply")), IoError);
}
