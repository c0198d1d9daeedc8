#pragma once
// SHA-256 (FIPS 180-4): the content address of cached per-scene work (docs/performance.md §Cache)
// and the checksum that verifies an entry before it is trusted.

#include <array>
#include <cstdint>
#include <string>
#include <string_view>

namespace occamview {

class Sha256 {
 public:
  Sha256();
  Sha256& update(const void* data, std::size_t bytes);
  Sha256& update(std::string_view s) { return update(s.data(), s.size()); }
  /// The digest of everything given so far; the object is then spent (update() throws).
  std::array<std::uint8_t, 32> digest();
  /// digest() as 64 lower-case hex digits.
  std::string hex();

 private:
  void block(const std::uint8_t* p);
  std::array<std::uint32_t, 8> h_;
  std::array<std::uint8_t, 64> buf_{};
  std::size_t buf_len_ = 0;
  std::uint64_t total_ = 0;
  bool done_ = false;
};

/// SHA-256 of `bytes` as hex.
std::string sha256Hex(std::string_view bytes);

}  // namespace occamview
