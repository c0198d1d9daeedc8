#pragma once
// A general PLY reader (ascii, binary_little_endian, binary_big_endian) and a binary writer, of a
// whole PlyData or of one element streamed by columns (the 3DGS map, the coverage labels). Used
// for native scene meshes, Replica and MP3D meshes.

#include <cstdint>
#include <cstring>
#include <functional>
#include <string>
#include <type_traits>
#include <vector>

namespace occamview {

enum class PlyType : std::uint8_t { kInt8, kUint8, kInt16, kUint16, kInt32, kUint32, kFloat32, kFloat64 };

/// One property of an element. Scalars: `values` has one entry per element row. Lists: `values`
/// holds all items back to back and `list_offsets` has rows+1 entries (row r spans
/// values[list_offsets[r] .. list_offsets[r+1])).
struct PlyProperty {
  std::string name;
  PlyType type = PlyType::kFloat32;
  bool is_list = false;
  PlyType count_type = PlyType::kUint8;
  std::vector<double> values;
  std::vector<std::uint32_t> list_offsets;
};

struct PlyElement {
  std::string name;
  std::size_t count = 0;
  std::vector<PlyProperty> properties;

  /// nullptr when absent.
  const PlyProperty* find(const std::string& property) const;
  /// Throws FormatError naming `file` when absent.
  const PlyProperty& require(const std::string& property, const std::string& file) const;
};

struct PlyData {
  std::vector<PlyElement> elements;
  std::vector<std::string> comments;
  const PlyElement* find(const std::string& element) const;
  const PlyElement& require(const std::string& element, const std::string& file) const;
};

/// Reads a whole PLY file. Throws IoError / FormatError naming the file, the element and the row
/// at fault on a bad header, unknown types, truncated payloads or malformed ascii numbers.
PlyData readPly(const std::string& path);
/// The same from the bytes of a PLY file; `path` names it in errors.
PlyData parsePly(const std::string& content, const std::string& path);

/// Writes binary little-endian PLY, atomically (temporary file, then rename). Scalar properties
/// are written in their declared type (values are rounded for integer types).
void writePly(const std::string& path, const PlyData& data);
/// The header writePly writes for `data` (binary little-endian; property values are not read).
std::string plyHeader(const PlyData& data);

/// Size of one value of the type in bytes.
std::size_t plyTypeSize(PlyType t);

/// The PLY type of a C++ arithmetic type V (float → kFloat32, std::int32_t → kInt32, …).
template <typename V>
constexpr PlyType plyTypeOf() {
  if constexpr (std::is_same_v<V, std::int8_t>) return PlyType::kInt8;
  if constexpr (std::is_same_v<V, std::uint8_t>) return PlyType::kUint8;
  if constexpr (std::is_same_v<V, std::int16_t>) return PlyType::kInt16;
  if constexpr (std::is_same_v<V, std::uint16_t>) return PlyType::kUint16;
  if constexpr (std::is_same_v<V, std::int32_t>) return PlyType::kInt32;
  if constexpr (std::is_same_v<V, std::uint32_t>) return PlyType::kUint32;
  if constexpr (std::is_same_v<V, float>) return PlyType::kFloat32;
  if constexpr (std::is_same_v<V, double>) return PlyType::kFloat64;
  static_assert(std::is_arithmetic_v<V>, "a PLY value is an arithmetic type");
  return PlyType::kFloat64;
}

/// One scalar property of a streamed element (writePlyColumns): its name and type and the source
/// of its values. fill(first, count, dst, stride) writes the values of rows [first, first + count)
/// (little-endian, plyTypeSize(type) bytes each) at dst, dst + stride, … — a block of rows at a
/// time, so that no column of the whole element needs to exist.
struct PlyColumn {
  std::string name;
  PlyType type = PlyType::kFloat32;
  std::function<void(std::size_t first, std::size_t count, char* dst, std::size_t stride)> fill;
};

/// The column `name` whose row i holds value(i), a V (the property's type is V's).
template <typename V, typename F>
PlyColumn plyColumn(std::string name, F value) {
  return {std::move(name), plyTypeOf<V>(), [value](std::size_t first, std::size_t count, char* dst, std::size_t stride) {
            for (std::size_t r = 0; r < count; ++r) {
              const V v = value(first + r);
              std::memcpy(dst + r * stride, &v, sizeof v);  // (a little-endian host: ply_io.cpp asserts it)
            }
          }};
}

/// Writes a binary little-endian PLY of one element `element` of `rows` fixed-size rows, the
/// columns in order, atomically (temporary file, then rename): the header is plyHeader's for
/// that element, the rows go out in blocks. Throws IoError naming the file.
void writePlyColumns(const std::string& path, const std::string& element, std::size_t rows, const std::vector<PlyColumn>& columns,
                     const std::vector<std::string>& comments = {});

}  // namespace occamview
