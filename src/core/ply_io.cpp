#include "occamview/core/ply_io.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "occamview/core/error.h"
#include "occamview/core/file_io.h"

namespace occamview {
namespace {

PlyType parseType(const std::string& s, const std::string& file) {
  if (s == "char" || s == "int8") return PlyType::kInt8;
  if (s == "uchar" || s == "uint8") return PlyType::kUint8;
  if (s == "short" || s == "int16") return PlyType::kInt16;
  if (s == "ushort" || s == "uint16") return PlyType::kUint16;
  if (s == "int" || s == "int32") return PlyType::kInt32;
  if (s == "uint" || s == "uint32") return PlyType::kUint32;
  if (s == "float" || s == "float32") return PlyType::kFloat32;
  if (s == "double" || s == "float64") return PlyType::kFloat64;
  throw FormatError(file + ": unknown PLY property type '" + s + "'");
}

const char* typeName(PlyType t) {
  switch (t) {
    case PlyType::kInt8:
      return "char";
    case PlyType::kUint8:
      return "uchar";
    case PlyType::kInt16:
      return "short";
    case PlyType::kUint16:
      return "ushort";
    case PlyType::kInt32:
      return "int";
    case PlyType::kUint32:
      return "uint";
    case PlyType::kFloat32:
      return "float";
    case PlyType::kFloat64:
      return "double";
  }
  return "?";
}

template <typename T>
T loadLe(const char* p, bool big_endian) {
  T v;
  char b[sizeof(T)];
  std::memcpy(b, p, sizeof(T));
  if (big_endian) {
    for (std::size_t i = 0; i < sizeof(T) / 2; ++i) std::swap(b[i], b[sizeof(T) - 1 - i]);
  }
  std::memcpy(&v, b, sizeof(T));
  return v;
}

double decode(PlyType t, const char* p, bool be) {
  switch (t) {
    case PlyType::kInt8:
      return static_cast<double>(static_cast<std::int8_t>(*p));
    case PlyType::kUint8:
      return static_cast<double>(static_cast<std::uint8_t>(*p));
    case PlyType::kInt16:
      return loadLe<std::int16_t>(p, be);
    case PlyType::kUint16:
      return loadLe<std::uint16_t>(p, be);
    case PlyType::kInt32:
      return loadLe<std::int32_t>(p, be);
    case PlyType::kUint32:
      return loadLe<std::uint32_t>(p, be);
    case PlyType::kFloat32:
      return loadLe<float>(p, be);
    case PlyType::kFloat64:
      return loadLe<double>(p, be);
  }
  return 0.0;
}

template <typename T>
void storeLe(char* dst, T v) {
  std::memcpy(dst, &v, sizeof(T));
}

// One value at dst, in the type's little-endian bytes (integers rounded to nearest).
void encodeAt(char* dst, PlyType t, double v) {
  switch (t) {
    case PlyType::kInt8:
      storeLe(dst, static_cast<std::int8_t>(std::lround(v)));
      break;
    case PlyType::kUint8:
      storeLe(dst, static_cast<std::uint8_t>(std::lround(v)));
      break;
    case PlyType::kInt16:
      storeLe(dst, static_cast<std::int16_t>(std::lround(v)));
      break;
    case PlyType::kUint16:
      storeLe(dst, static_cast<std::uint16_t>(std::lround(v)));
      break;
    case PlyType::kInt32:
      storeLe(dst, static_cast<std::int32_t>(std::llround(v)));
      break;
    case PlyType::kUint32:
      storeLe(dst, static_cast<std::uint32_t>(std::llround(v)));
      break;
    case PlyType::kFloat32:
      storeLe(dst, static_cast<float>(v));
      break;
    case PlyType::kFloat64:
      storeLe(dst, v);
      break;
  }
}

}  // namespace

static_assert(std::endian::native == std::endian::little, "OccamView assumes a little-endian host");

std::size_t plyTypeSize(PlyType t) {
  switch (t) {
    case PlyType::kInt8:
    case PlyType::kUint8:
      return 1;
    case PlyType::kInt16:
    case PlyType::kUint16:
      return 2;
    case PlyType::kInt32:
    case PlyType::kUint32:
    case PlyType::kFloat32:
      return 4;
    case PlyType::kFloat64:
      return 8;
  }
  return 0;
}

const PlyProperty* PlyElement::find(const std::string& property) const {
  for (const auto& p : properties) {
    if (p.name == property) return &p;
  }
  return nullptr;
}

const PlyProperty& PlyElement::require(const std::string& property, const std::string& file) const {
  const PlyProperty* p = find(property);
  if (!p) throw FormatError(file + ": element '" + name + "' has no property '" + property + "'");
  return *p;
}

const PlyElement* PlyData::find(const std::string& element) const {
  for (const auto& e : elements) {
    if (e.name == element) return &e;
  }
  return nullptr;
}

const PlyElement& PlyData::require(const std::string& element, const std::string& file) const {
  const PlyElement* e = find(element);
  if (!e) throw FormatError(file + ": no element '" + element + "'");
  return *e;
}

PlyData readPly(const std::string& path) {
  requireRegularFile(path, "PLY file");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw IoError("cannot open " + path);
  const std::string content((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  return parsePly(content, path);
}

namespace {

enum class PlyFormat { kAscii, kLittleEndian, kBigEndian };

// The header: elements and properties (no values yet), the format, and the offset of the body.
struct PlyHeader {
  PlyData data;
  PlyFormat format = PlyFormat::kAscii;
  std::size_t body = 0;
};

// One "property" line after its keyword.
PlyProperty parsePropertyLine(std::istringstream& ls, const std::string& line, const std::string& path) {
  PlyProperty p;
  std::string t;
  ls >> t;
  if (t == "list") {
    std::string ct, it;
    ls >> ct >> it >> p.name;
    p.is_list = true;
    p.count_type = parseType(ct, path);
    p.type = parseType(it, path);
  } else {
    p.type = parseType(t, path);
    ls >> p.name;
  }
  if (p.name.empty()) throw FormatError(path + ": bad property line '" + line + "'");
  return p;
}

PlyHeader parsePlyHeader(const std::string& content, const std::string& path) {
  std::size_t pos = 0;
  auto nextLine = [&](std::string& line) {
    if (pos >= content.size()) return false;
    std::size_t e = content.find('\n', pos);
    if (e == std::string::npos) e = content.size();
    line = content.substr(pos, e - pos);
    if (!line.empty() && line.back() == '\r') line.pop_back();
    pos = e + 1;
    return true;
  };
  std::string line;
  if (!nextLine(line) || line != "ply") throw FormatError(path + ": not a PLY file (no 'ply' magic)");
  PlyHeader h;
  PlyData& data = h.data;
  bool have_format = false, end_header = false;
  while (nextLine(line)) {
    std::istringstream ls(line);
    std::string kw;
    ls >> kw;
    if (kw.empty()) continue;
    if (kw == "format") {
      std::string f;
      ls >> f;
      if (f == "ascii")
        h.format = PlyFormat::kAscii;
      else if (f == "binary_little_endian")
        h.format = PlyFormat::kLittleEndian;
      else if (f == "binary_big_endian")
        h.format = PlyFormat::kBigEndian;
      else
        throw FormatError(path + ": unknown PLY format '" + f + "'");
      have_format = true;
    } else if (kw == "comment" || kw == "obj_info") {
      data.comments.push_back(line.size() > kw.size() + 1 ? line.substr(kw.size() + 1) : "");
    } else if (kw == "element") {
      PlyElement e;
      long long n = -1;
      ls >> e.name >> n;
      if (e.name.empty() || n < 0) throw FormatError(path + ": bad element line '" + line + "'");
      e.count = static_cast<std::size_t>(n);
      data.elements.push_back(e);
    } else if (kw == "property") {
      if (data.elements.empty()) throw FormatError(path + ": property before any element");
      data.elements.back().properties.push_back(parsePropertyLine(ls, line, path));
    } else if (kw == "end_header") {
      end_header = true;
      break;
    } else {
      throw FormatError(path + ": unknown PLY header keyword '" + kw + "'");
    }
  }
  if (!have_format || !end_header) throw FormatError(path + ": PLY header incomplete");
  h.body = std::min(pos, content.size());  // "end_header" on the last line, without its newline
  // Every row takes at least one byte: a count beyond the bytes left, or rows without properties,
  // promise data that cannot be there (and would only spin).
  for (const auto& e : data.elements) {
    if (e.count > 0 && e.properties.empty()) {
      throw FormatError(path + ": element '" + e.name + "' has " + std::to_string(e.count) + " rows and no properties");
    }
    if (e.count > content.size() - h.body) {
      throw FormatError(path + ": truncated: element '" + e.name + "' has " + std::to_string(e.count) + " rows, " +
                        std::to_string(content.size() - h.body) + " bytes left");
    }
  }
  return h;
}

void readAsciiBody(const std::string& content, std::size_t pos, PlyData& data, const std::string& path) {
  std::istringstream body(content.substr(pos));
  for (auto& e : data.elements) {
    for (auto& p : e.properties) {
      p.values.reserve(std::min<std::size_t>(e.count, content.size()));  // a count is no promise of data
      if (p.is_list) p.list_offsets.assign(1, 0);
    }
    for (std::size_t r = 0; r < e.count; ++r) {
      for (auto& p : e.properties) {
        double v;
        if (p.is_list) {
          double n;
          if (!(body >> n) || !(n >= 0 && n <= static_cast<double>(content.size()))) {
            throw FormatError(path + ": element '" + e.name + "' row " + std::to_string(r) + ": bad list count for '" + p.name +
                              "'");
          }
          for (long k = 0; k < static_cast<long>(n); ++k) {
            if (!(body >> v)) {
              throw FormatError(path + ": element '" + e.name + "' row " + std::to_string(r) + ": truncated list '" + p.name +
                                "'");
            }
            p.values.push_back(v);
          }
          p.list_offsets.push_back(static_cast<std::uint32_t>(p.values.size()));
        } else {
          if (!(body >> v)) {
            throw FormatError(path + ": element '" + e.name + "' row " + std::to_string(r) +
                              ": missing or malformed value for '" + p.name + "'");
          }
          p.values.push_back(v);
        }
      }
    }
  }
  std::string rest;
  if (body >> rest) {
    throw FormatError(path + ": data after the last element ('" + rest.substr(0, 20) +
                      "…': an element count smaller than the data?)");
  }
}

void readBinaryBody(const std::string& content, std::size_t pos, bool be, PlyData& data, const std::string& path) {
  const char* buf = content.data();
  const std::size_t end = content.size();
  auto truncated = [&](const PlyElement& e, std::size_t r) {
    return FormatError(path + ": truncated in element '" + e.name + "' row " + std::to_string(r));
  };
  for (auto& e : data.elements) {
    bool all_scalar = true;
    std::size_t row_bytes = 0;
    for (auto& p : e.properties) {
      if (p.is_list) all_scalar = false;
      row_bytes += plyTypeSize(p.type);
      p.values.reserve(std::min<std::size_t>(e.count, content.size()));
      if (p.is_list) p.list_offsets.assign(1, 0);
    }
    if (all_scalar && (e.count > end || e.count * row_bytes > end - pos)) {
      throw FormatError(path + ": truncated: element '" + e.name + "' needs " + std::to_string(e.count * row_bytes) + " bytes, " +
                        std::to_string(end - pos) + " left");
    }
    for (std::size_t r = 0; r < e.count; ++r) {
      for (auto& p : e.properties) {
        if (p.is_list) {
          const std::size_t cs = plyTypeSize(p.count_type);
          if (pos + cs > end) throw truncated(e, r);
          const double nd = decode(p.count_type, buf + pos, be);
          pos += cs;
          if (!(nd >= 0 && nd <= static_cast<double>(end))) {  // negative, NaN, or more items than bytes
            throw FormatError(path + ": bad list count in element '" + e.name + "' row " + std::to_string(r));
          }
          const auto n = static_cast<std::size_t>(nd);
          const std::size_t is = plyTypeSize(p.type);
          if (pos + n * is > end) throw truncated(e, r);
          for (std::size_t k = 0; k < n; ++k) {
            p.values.push_back(decode(p.type, buf + pos, be));
            pos += is;
          }
          p.list_offsets.push_back(static_cast<std::uint32_t>(p.values.size()));
        } else {
          const std::size_t s = plyTypeSize(p.type);
          if (pos + s > end) throw truncated(e, r);
          p.values.push_back(decode(p.type, buf + pos, be));
          pos += s;
        }
      }
    }
  }
  if (pos != end) {
    throw FormatError(path + ": " + std::to_string(end - pos) +
                      " bytes after the last element (an element count smaller than the data?)");
  }
}

}  // namespace

PlyData parsePly(const std::string& content, const std::string& path) {
  PlyHeader h = parsePlyHeader(content, path);
  if (h.format == PlyFormat::kAscii) {
    readAsciiBody(content, h.body, h.data, path);
  } else {
    readBinaryBody(content, h.body, h.format == PlyFormat::kBigEndian, h.data, path);
  }
  return std::move(h.data);
}

std::string plyHeader(const PlyData& data) {
  std::string out = "ply\nformat binary_little_endian 1.0\n";
  for (const auto& c : data.comments) out += "comment " + c + "\n";
  for (const auto& e : data.elements) {
    out += "element " + e.name + " " + std::to_string(e.count) + "\n";
    for (const auto& p : e.properties) {
      if (p.is_list)
        out += std::string("property list ") + typeName(p.count_type) + " " + typeName(p.type) + " " + p.name + "\n";
      else
        out += std::string("property ") + typeName(p.type) + " " + p.name + "\n";
    }
  }
  out += "end_header\n";
  return out;
}

namespace {

// The fixed-size rows of one element's columns, in blocks of rows.
void writeColumnRows(std::ostream& out, std::size_t rows, const std::vector<PlyColumn>& columns) {
  std::size_t row = 0;
  for (const auto& c : columns) row += plyTypeSize(c.type);
  if (row == 0 || rows == 0) return;
  const std::size_t block = std::max<std::size_t>(1, (std::size_t{1} << 17) / row);
  std::vector<char> buf(row * std::min(block, rows));
  for (std::size_t first = 0; first < rows; first += block) {
    const std::size_t m = std::min(block, rows - first);
    std::size_t offset = 0;
    for (const auto& c : columns) {
      c.fill(first, m, buf.data() + offset, row);
      offset += plyTypeSize(c.type);
    }
    out.write(buf.data(), static_cast<std::streamsize>(m * row));
  }
}

// The element's properties as columns (scalar properties only).
std::vector<PlyColumn> columnsOf(const PlyElement& e) {
  std::vector<PlyColumn> cols;
  for (const auto& p : e.properties) {
    const std::vector<double>& v = p.values;
    const PlyType t = p.type;
    cols.push_back({p.name, t, [&v, t](std::size_t first, std::size_t count, char* dst, std::size_t stride) {
                      if (t == PlyType::kFloat32) {
                        for (std::size_t r = 0; r < count; ++r) storeLe(dst + r * stride, static_cast<float>(v[first + r]));
                      } else {
                        for (std::size_t r = 0; r < count; ++r) encodeAt(dst + r * stride, t, v[first + r]);
                      }
                    }});
  }
  return cols;
}

}  // namespace

void writePlyColumns(const std::string& path, const std::string& element, std::size_t rows, const std::vector<PlyColumn>& columns,
                     const std::vector<std::string>& comments) {
  PlyData d;
  d.comments = comments;
  PlyElement e{element, rows, {}};
  for (const auto& c : columns) e.properties.push_back(PlyProperty{c.name, c.type});
  d.elements.push_back(std::move(e));
  const std::string header = plyHeader(d);
  writeFileAtomically(path, [&](std::ostream& out) {
    out.write(header.data(), static_cast<std::streamsize>(header.size()));
    writeColumnRows(out, rows, columns);
  });
}

void writePly(const std::string& path, const PlyData& data) {
  for (const auto& e : data.elements) {
    for (const auto& p : e.properties) {
      if (p.is_list) {
        if (p.list_offsets.size() != e.count + 1) {
          throw ConfigError("writePly " + path + ": list '" + p.name + "' has " + std::to_string(p.list_offsets.size()) +
                            " offsets for " + std::to_string(e.count) + " rows");
        }
      } else if (p.values.size() != e.count) {
        throw ConfigError("writePly " + path + ": property '" + p.name + "' has " + std::to_string(p.values.size()) +
                          " values for " + std::to_string(e.count) + " rows");
      }
    }
  }
  const std::string header = plyHeader(data);
  writeFileAtomically(path, [&](std::ostream& out) {
    out.write(header.data(), static_cast<std::streamsize>(header.size()));
    for (const auto& e : data.elements) {
      const bool lists = std::any_of(e.properties.begin(), e.properties.end(), [](const PlyProperty& p) { return p.is_list; });
      if (!lists) {  // fixed-size rows: down the columns, a block of rows at a time
        writeColumnRows(out, e.count, columnsOf(e));
        continue;
      }
      std::string rows;  // rows with lists: value by value
      char b[8];
      for (std::size_t r = 0; r < e.count; ++r) {
        for (const auto& p : e.properties) {
          if (p.is_list) {
            const auto lb = p.list_offsets[r], le = p.list_offsets[r + 1];
            encodeAt(b, p.count_type, le - lb);
            rows.append(b, plyTypeSize(p.count_type));
            for (auto k = lb; k < le; ++k) {
              encodeAt(b, p.type, p.values[k]);
              rows.append(b, plyTypeSize(p.type));
            }
          } else {
            encodeAt(b, p.type, p.values[r]);
            rows.append(b, plyTypeSize(p.type));
          }
        }
      }
      out.write(rows.data(), static_cast<std::streamsize>(rows.size()));
    }
  });
}

}  // namespace occamview
