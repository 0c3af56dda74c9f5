#include "core/bridge/auth.h"

#include "core/bridge/decode.h"

#include <gtest/gtest.h>

#include <sonarfleet/robot_directive_t.hpp>
#include <sonarfleet/task_t.hpp>

namespace sonarfleet::bridge {
namespace {

using security::AuthVerdict;
using security::KeyRole;

security::Keyring Keys() {
  security::Keyring k;
  EXPECT_TRUE(k.Add({1, KeyRole::kServer, security::RandomSecret()}));
  EXPECT_TRUE(k.Add({2, KeyRole::kOperator, security::RandomSecret()}));
  return k;
}

robot_directive_t Directive() {
  robot_directive_t d{};
  d.utime = 5'000'000;
  d.robot_id = "r0";
  d.mode = robot_directive_t::MODE_RUN;
  d.has_task = true;
  d.task.task_id = "t1";
  d.task.target.x_m = 2.0;
  d.num_waypoints = 0;
  return d;
}

TEST(Auth, SignedMessagesVerifyAndAnyChangeBreaksThem) {
  const auto keys = Keys();
  auto d = Directive();
  Sign(&d, *keys.Find(1), 42, d.utime);
  EXPECT_EQ(CheckSignature(d, keys, KeyRole::kServer), AuthVerdict::kOk);
  auto moved = d;
  moved.task.target.x_m = 2.5;
  EXPECT_EQ(CheckSignature(moved, keys, KeyRole::kServer), AuthVerdict::kBadSignature);
  auto reseq = d;
  reseq.auth.seq = 43;
  EXPECT_EQ(CheckSignature(reseq, keys, KeyRole::kServer), AuthVerdict::kBadSignature) << "seq is covered";
  EXPECT_EQ(CheckSignature(d, keys, KeyRole::kOperator), AuthVerdict::kWrongRole);
  auto by_operator = Directive();
  Sign(&by_operator, *keys.Find(2), 1, d.utime);
  EXPECT_EQ(CheckSignature(by_operator, keys, KeyRole::kServer), AuthVerdict::kWrongRole)
      << "an operator key cannot sign what only the server may send";
  EXPECT_EQ(CheckSignature(Directive(), keys, KeyRole::kServer), AuthVerdict::kUnsigned);
  auto unknown = d;
  unknown.auth.key_id = 9;
  EXPECT_EQ(CheckSignature(unknown, keys, KeyRole::kServer), AuthVerdict::kUnknownKey);
  // Same id, different secret (another classroom's key file).
  security::Keyring other;
  ASSERT_TRUE(other.Add({1, KeyRole::kServer, security::RandomSecret()}));
  EXPECT_EQ(CheckSignature(d, other, KeyRole::kServer), AuthVerdict::kBadSignature);
}

TEST(Auth, SurvivesEncodingAndNestedSignaturesStayValid) {
  const auto keys = Keys();
  task_t t{};
  t.task_id = "t7";
  t.priority = 3;
  Sign(&t, *keys.Find(2), 7, 1'000'000);
  auto d = Directive();
  d.task = t;
  Sign(&d, *keys.Find(1), 8, 2'000'000);
  std::vector<uint8_t> wire(d.getEncodedSize());
  d.encode(wire.data(), 0, static_cast<int>(wire.size()));
  lcm::ReceiveBuffer rbuf{wire.data(), static_cast<uint32_t>(wire.size()), 0};
  auto decoded = Decode<robot_directive_t>(&rbuf, "DIRECTIVE_r0");
  ASSERT_TRUE(decoded) << decoded.error();
  const robot_directive_t& received = *decoded;
  EXPECT_EQ(CheckSignature(received, keys, KeyRole::kServer), AuthVerdict::kOk);
  EXPECT_EQ(CheckSignature(received.task, keys, KeyRole::kOperator), AuthVerdict::kOk);
}

TEST(Auth, VerifierRejectsReplaysAndStaleCommands) {
  const auto keys = Keys();
  Signer server(*keys.Find(1), 1000);
  Verifier verifier(keys, {/*max_clock_difference_s=*/10.0});
  auto d = Directive();
  server.Sign(&d, 5'000'000);
  EXPECT_EQ(verifier.Verify(d, "DIRECTIVE_r0", KeyRole::kServer, 5'100'000), AuthVerdict::kOk);
  EXPECT_EQ(verifier.Verify(d, "DIRECTIVE_r0", KeyRole::kServer, 5'200'000), AuthVerdict::kReplayed);
  auto next = Directive();
  server.Sign(&next, 6'000'000);
  EXPECT_EQ(verifier.Verify(next, "DIRECTIVE_r0", KeyRole::kServer, 6'000'000), AuthVerdict::kOk);
  auto late = Directive();
  server.Sign(&late, 6'000'000);
  EXPECT_EQ(verifier.Verify(late, "DIRECTIVE_r0", KeyRole::kServer, 30'000'000), AuthVerdict::kStale);
}

}  // namespace
}  // namespace sonarfleet::bridge
