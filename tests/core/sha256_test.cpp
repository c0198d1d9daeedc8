// SHA-256 against the FIPS 180-4 / NIST example digests, and split updates against one.

#include "occamview/core/sha256.h"

#include <gtest/gtest.h>

#include <random>
#include <string>

namespace occamview {
namespace {

TEST(Sha256, NistExamples) {
  EXPECT_EQ(sha256Hex(""), "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
  EXPECT_EQ(sha256Hex("abc"), "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  EXPECT_EQ(sha256Hex("abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq"),
            "248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1");
  EXPECT_EQ(sha256Hex(std::string(1000000, 'a')), "cdc76e5c9914fb9281a1c7e284d73e67f1809a48a497200e046d39ccc7112cd0");
}

TEST(Sha256, UpdatesInPiecesGiveTheDigestOfTheWhole) {
  std::mt19937 rng(7);
  std::string s(1000, '\0');
  for (char& c : s) c = static_cast<char>(rng());
  const std::string whole = sha256Hex(s);
  for (int trial = 0; trial < 50; ++trial) {
    Sha256 h;
    std::size_t at = 0;
    while (at < s.size()) {
      const std::size_t n = std::min<std::size_t>(s.size() - at, rng() % 130);
      h.update(s.data() + at, n);
      at += n;
    }
    EXPECT_EQ(h.hex(), whole);
  }
  Sha256 spent;
  spent.digest();
  EXPECT_THROW(spent.update("x"), std::logic_error);
}

}  // namespace
}  // namespace occamview
