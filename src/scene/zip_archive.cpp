#include "occamview/scene/zip_archive.h"

#include <zip.h>

#include <algorithm>
#include <cstdint>
#include <mutex>

#include "occamview/core/error.h"

namespace occamview {

struct ZipArchive::Impl {
  zip_t* archive = nullptr;
  mutable std::mutex mutex;  // libzip archives are not safe for concurrent reads
  ~Impl() {
    if (archive) zip_discard(archive);
  }
};

ZipArchive::ZipArchive(const std::string& path) : impl_(std::make_unique<Impl>()), path_(path) {
  int err = 0;
  impl_->archive = zip_open(path.c_str(), ZIP_RDONLY, &err);
  if (!impl_->archive) {
    zip_error_t ze;
    zip_error_init_with_code(&ze, err);
    const std::string msg = zip_error_strerror(&ze);
    zip_error_fini(&ze);
    throw IoError("cannot open zip archive " + path + ": " + msg);
  }
}

ZipArchive::~ZipArchive() = default;

bool ZipArchive::contains(const std::string& entry) const {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  return zip_name_locate(impl_->archive, entry.c_str(), 0) >= 0;
}

std::string ZipArchive::read(const std::string& entry) const {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  zip_stat_t st;
  zip_stat_init(&st);
  if (zip_stat(impl_->archive, entry.c_str(), 0, &st) != 0 || !(st.valid & ZIP_STAT_SIZE)) {
    throw NotFoundError(path_ + ": no entry '" + entry + "'");
  }
  // The declared size is allocated up front: it must be one the stored bytes can produce (deflate
  // expands at most ~1032:1) and below 1 GiB, or a few bytes of header could claim gigabytes.
  const zip_uint64_t stored = (st.valid & ZIP_STAT_COMP_SIZE) ? st.comp_size : st.size;
  if (st.size > (zip_uint64_t{1} << 30) || st.size > 1100 * stored + (zip_uint64_t{1} << 20)) {
    throw FormatError(path_ + ": entry '" + entry + "' claims " + std::to_string(st.size) + " bytes from " +
                      std::to_string(stored) + " stored (a corrupt or hostile archive)");
  }
  zip_file_t* f = zip_fopen(impl_->archive, entry.c_str(), 0);
  if (!f) throw IoError(path_ + ": cannot open entry '" + entry + "'");
  std::string out(st.size, '\0');
  const zip_int64_t n = zip_fread(f, out.data(), st.size);
  zip_fclose(f);
  if (n < 0 || static_cast<zip_uint64_t>(n) != st.size) {
    throw IoError(path_ + ": truncated entry '" + entry + "'");
  }
  return out;
}

std::vector<std::string> ZipArchive::list(const std::string& prefix) const {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  std::vector<std::string> names;
  const zip_int64_t n = zip_get_num_entries(impl_->archive, 0);
  for (zip_int64_t i = 0; i < n; ++i) {
    const char* name = zip_get_name(impl_->archive, static_cast<zip_uint64_t>(i), 0);
    if (name && std::string_view(name).starts_with(prefix)) names.emplace_back(name);
  }
  std::sort(names.begin(), names.end());
  return names;
}

std::vector<std::string> javaClassUtf8Constants(const std::string& b, const std::string& what) {
  std::size_t pos = 0;
  auto need = [&](std::size_t n) {
    if (pos + n > b.size()) throw FormatError(what + ": truncated class file at byte " + std::to_string(pos));
  };
  auto u1 = [&]() {
    need(1);
    return static_cast<std::uint8_t>(b[pos++]);
  };
  auto u2 = [&]() {
    const std::uint32_t hi = u1();
    return static_cast<std::uint16_t>((hi << 8) | u1());
  };
  need(10);
  if (static_cast<std::uint8_t>(b[0]) != 0xCA || static_cast<std::uint8_t>(b[1]) != 0xFE ||
      static_cast<std::uint8_t>(b[2]) != 0xBA || static_cast<std::uint8_t>(b[3]) != 0xBE) {
    throw FormatError(what + ": not a Java class file (bad magic)");
  }
  pos = 8;
  const std::uint16_t count = u2();
  std::vector<std::string> out;
  for (std::uint16_t i = 1; i < count; ++i) {
    const std::uint8_t tag = u1();
    switch (tag) {
      case 1: {  // CONSTANT_Utf8
        const std::uint16_t len = u2();
        need(len);
        std::string s;
        s.reserve(len);
        for (std::size_t k = pos; k < pos + len; ++k) {
          const auto c = static_cast<std::uint8_t>(b[k]);
          // Modified UTF-8 writes U+0000 as C0 80; everything else is plain UTF-8 for the BMP.
          if (c == 0xC0 && k + 1 < pos + len && static_cast<std::uint8_t>(b[k + 1]) == 0x80) {
            s.push_back('\0');
            ++k;
          } else {
            s.push_back(static_cast<char>(c));
          }
        }
        pos += len;
        out.push_back(std::move(s));
        break;
      }
      case 3:
      case 4:
        need(4);
        pos += 4;
        break;  // int, float
      case 5:
      case 6:
        need(8);
        pos += 8;
        ++i;
        break;  // long, double take two slots
      case 7:
      case 8:
      case 16:
      case 19:
      case 20:
        need(2);
        pos += 2;
        break;
      case 9:
      case 10:
      case 11:
      case 12:
      case 17:
      case 18:
        need(4);
        pos += 4;
        break;
      case 15:
        need(3);
        pos += 3;
        break;
      default:
        throw FormatError(what + ": unknown constant pool tag " + std::to_string(tag) + " at entry " + std::to_string(i));
    }
  }
  return out;
}

}  // namespace occamview
