#include "core/security/hmac_sha256.h"

#include <gtest/gtest.h>

#include <string>

namespace sonarfleet::security {
namespace {

std::string Hex(const Digest& d) {
  static const char* k = "0123456789abcdef";
  std::string s;
  for (uint8_t b : d) s += std::string{k[b >> 4], k[b & 15]};
  return s;
}

// RFC 4231, test cases 1 and 2.
TEST(HmacSha256, MatchesRfc4231Vectors) {
  const std::vector<uint8_t> key1(20, 0x0b);
  const std::string data1 = "Hi There";
  EXPECT_EQ(Hex(HmacSha256(key1, reinterpret_cast<const uint8_t*>(data1.data()), data1.size())),
            "b0344c61d8db38535ca8afceaf0bf12b881dc200c9833da726e9376c2e32cff7");
  const std::string k2 = "Jefe";
  const std::string data2 = "what do ya want for nothing?";
  EXPECT_EQ(Hex(HmacSha256({k2.begin(), k2.end()}, reinterpret_cast<const uint8_t*>(data2.data()), data2.size())),
            "5bdcc146bf60754e6a042426089575c75a003f089d2739839dec58b964ec3843");
}

TEST(Sha256, MatchesFips180Example) {
  const std::string abc = "abc";
  EXPECT_EQ(Hex(Sha256(reinterpret_cast<const uint8_t*>(abc.data()), abc.size())),
            "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
}

TEST(HmacSha256, CompareFindsAnyDifferingByte) {
  Digest a{}, b{};
  EXPECT_TRUE(DigestsEqual(a.data(), b.data()));
  b[31] = 1;
  EXPECT_FALSE(DigestsEqual(a.data(), b.data()));
}

}  // namespace
}  // namespace sonarfleet::security
