#include "core/security/replay_guard.h"

#include <gtest/gtest.h>

#include "core/security/keyring.h"

namespace sonarfleet::security {
namespace {

TEST(ReplayGuard, RejectsOldSeqPerKeyAndChannelAndStaleTimes) {
  ReplayGuard g({/*max_clock_difference_s=*/5.0});
  const int64_t now = 100'000'000;
  EXPECT_EQ(g.Check(1, "DIRECTIVE_r0", 10, now, now), AuthVerdict::kOk);
  g.Accept(1, "DIRECTIVE_r0", 10);
  EXPECT_EQ(g.Check(1, "DIRECTIVE_r0", 10, now, now), AuthVerdict::kReplayed);
  EXPECT_EQ(g.Check(1, "DIRECTIVE_r0", 9, now, now), AuthVerdict::kReplayed);
  EXPECT_EQ(g.Check(1, "DIRECTIVE_r0", 11, now, now), AuthVerdict::kOk);
  EXPECT_EQ(g.Check(1, "DIRECTIVE_r1", 5, now, now), AuthVerdict::kOk) << "another channel has its own sequence";
  EXPECT_EQ(g.Check(2, "DIRECTIVE_r0", 5, now, now), AuthVerdict::kOk) << "another key has its own sequence";
  EXPECT_EQ(g.Check(1, "DIRECTIVE_r0", 12, now - 6'000'000, now), AuthVerdict::kStale);
  EXPECT_EQ(g.Check(1, "DIRECTIVE_r0", 12, now + 6'000'000, now), AuthVerdict::kStale);
  EXPECT_EQ(g.Check(1, "DIRECTIVE_r0", 12, now - 4'000'000, now), AuthVerdict::kOk);
  EXPECT_STREQ(AuthVerdictCounter(AuthVerdict::kUnsigned), "bad_signature");
  EXPECT_STREQ(AuthVerdictCounter(AuthVerdict::kReplayed), "replayed");
}

TEST(Keyring, ParsesSecretsAndRejectsBadKeys) {
  EXPECT_TRUE(ParseHexSecret("00112233445566778899aabbccddeeff"));
  EXPECT_FALSE(ParseHexSecret("0011"));                                 // too short
  EXPECT_FALSE(ParseHexSecret("00112233445566778899aabbccddeef"));      // odd
  EXPECT_FALSE(ParseHexSecret("00112233445566778899aabbccddeefg"));     // not hex
  Keyring ring;
  EXPECT_TRUE(ring.Add({1, KeyRole::kServer, RandomSecret()}));
  EXPECT_FALSE(ring.Add({1, KeyRole::kOperator, RandomSecret()})) << "duplicate id";
  EXPECT_FALSE(ring.Add({0, KeyRole::kOperator, RandomSecret()})) << "0 means unsigned";
  EXPECT_FALSE(ring.Add({2, KeyRole::kOperator, std::vector<uint8_t>(4, 1)})) << "short secret";
  ASSERT_NE(ring.FirstWithRole(KeyRole::kServer), nullptr);
  EXPECT_EQ(ring.FirstWithRole(KeyRole::kOperator), nullptr);
  EXPECT_NE(RandomSecret(), RandomSecret());
}

}  // namespace
}  // namespace sonarfleet::security
