#pragma once
// A general PLY reader (ascii, binary_little_endian, binary_big_endian) and a binary writer.
// Used for native scene meshes, Replica and MP3D meshes; the 3DGS map has its own writer on top.

#include <cstdint>
#include <string>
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

}  // namespace occamview
