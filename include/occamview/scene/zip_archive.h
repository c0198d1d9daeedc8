#pragma once
// Read-only access to a zip archive (a jar), through libzip behind a pImpl.

#include <memory>
#include <string>
#include <vector>

namespace occamview {

class ZipArchive {
 public:
  /// Throws IoError naming the path when the file is missing or not a zip archive.
  explicit ZipArchive(const std::string& path);
  ~ZipArchive();
  ZipArchive(const ZipArchive&) = delete;
  ZipArchive& operator=(const ZipArchive&) = delete;

  bool contains(const std::string& entry) const;
  /// Whole entry as bytes. Throws NotFoundError naming the archive and entry when absent.
  std::string read(const std::string& entry) const;
  /// Entry names that start with `prefix`, sorted.
  std::vector<std::string> list(const std::string& prefix = {}) const;
  const std::string& path() const { return path_; }

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  std::string path_;
};

/// The CONSTANT_Utf8 entries of a Java class file's constant pool, decoded from Java's "modified
/// UTF-8" to UTF-8. Throws FormatError naming `what` on a malformed class file.
std::vector<std::string> javaClassUtf8Constants(const std::string& class_bytes, const std::string& what);

}  // namespace occamview
