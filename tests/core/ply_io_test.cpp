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

// A streamed element of every scalar type, over several blocks of rows: the same bytes as
// writePly of the same values, and read back as written.
TEST(PlyIo, StreamedColumnsEqualWritePlyAcrossBlocks) {
  test::TempDir tmp;
  const std::size_t rows = 20011;  // several of the writer's blocks, the last one partial
  std::vector<std::int8_t> i8(rows);
  std::vector<std::uint16_t> u16(rows);
  std::vector<std::int32_t> i32(rows);
  std::vector<float> f32(rows);
  std::vector<double> f64(rows);
  for (std::size_t i = 0; i < rows; ++i) {
    i8[i] = static_cast<std::int8_t>(static_cast<int>(i % 256) - 128);
    u16[i] = static_cast<std::uint16_t>(i * 7);
    i32[i] = static_cast<std::int32_t>(i * 2654435761u);
    f32[i] = static_cast<float>(i) * 0.37f - 1e3f;
    f64[i] = 1.0 / (1.0 + static_cast<double>(i));
  }
  const std::vector<PlyColumn> cols{plyColumn<std::int8_t>("a", [&](std::size_t i) { return i8[i]; }),
                                    plyColumn<float>("b", [&](std::size_t i) { return f32[i]; }),
                                    plyColumn<std::uint16_t>("c", [&](std::size_t i) { return u16[i]; }),
                                    plyColumn<double>("d", [&](std::size_t i) { return f64[i]; }),
                                    plyColumn<std::int32_t>("e", [&](std::size_t i) { return i32[i]; })};
  writePlyColumns(tmp.str("s.ply"), "vertex", rows, cols, {"streamed"});
  PlyData d;
  d.comments = {"streamed"};
  PlyElement v{"vertex", rows, {}};
  const auto property = [&](const char* name, PlyType t, auto& src) {
    PlyProperty p{name, t};
    p.values.assign(src.begin(), src.end());
    v.properties.push_back(p);
  };
  property("a", PlyType::kInt8, i8);
  property("b", PlyType::kFloat32, f32);
  property("c", PlyType::kUint16, u16);
  property("d", PlyType::kFloat64, f64);
  property("e", PlyType::kInt32, i32);
  d.elements = {v};
  writePly(tmp.str("w.ply"), d);
  EXPECT_EQ(slurp(tmp.str("s.ply")), slurp(tmp.str("w.ply")));
  const PlyData r = readPly(tmp.str("s.ply"));
  ASSERT_EQ(r.elements.size(), 1u);
  for (std::size_t k = 0; k < 5; ++k) EXPECT_EQ(r.elements[0].properties[k].values, v.properties[k].values) << k;
  // No rows: the header alone.
  writePlyColumns(tmp.str("e.ply"), "vertex", 0, cols);
  EXPECT_EQ(readPly(tmp.str("e.ply")).elements[0].count, 0u);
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
