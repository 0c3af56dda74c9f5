#include "core/fleet/robot_health.h"

#include <gtest/gtest.h>

namespace sonarfleet::fleet {
namespace {

constexpr int64_t kS = 1'000'000;

// An agent reports on the wall clock until the simulator starts, then on sim time (far
// smaller): its new reports must count, or the robot stays silent forever.
TEST(HealthTracker, FollowsARobotWhoseClockJumpsBack) {
  HealthTracker t({/*silent_after_s=*/2.0, /*lost_after_s=*/10.0, /*stuck_after_s=*/5.0, /*clock_jump_back_s=*/60.0});
  const int64_t wall = 1'700'000'000 * kS;
  t.OnReport("r0", {wall, true, false, false});
  EXPECT_EQ(t.Evaluate(wall)[0].to, Health::kOk);
  t.OnReport("r0", {1 * kS, true, false, false});
  EXPECT_EQ(t.LastSeen("r0"), 1 * kS);
  EXPECT_TRUE(t.Evaluate(1 * kS).empty()) << "still ok on the new clock";
  t.OnReport("r0", {1 * kS - 30 * kS, true, false, false});  // late by 30 s: a late packet, ignored
  EXPECT_EQ(t.LastSeen("r0"), 1 * kS);
}

TEST(HealthTracker, SilentLostAndStuckAfterTheirTimeoutsOnly) {
  HealthTracker t({/*silent_after_s=*/2.0, /*lost_after_s=*/10.0, /*stuck_after_s=*/5.0});
  t.OnReport("r0", {1 * kS, true, false, false});
  auto c = t.Evaluate(1 * kS);
  ASSERT_EQ(c.size(), 1u);
  EXPECT_EQ(c[0].to, Health::kOk);
  EXPECT_TRUE(t.Evaluate(2 * kS).empty()) << "no change, nothing to tell";
  EXPECT_EQ(t.Evaluate(3 * kS + 1)[0].to, Health::kSilent);
  // Back, but lost: a short loss is not reported as lost yet.
  for (int s = 4; s <= 13; ++s) t.OnReport("r0", {s * kS, false, true, false});
  EXPECT_EQ(t.Evaluate(13 * kS)[0].to, Health::kNotLocalized);
  t.OnReport("r0", {14 * kS, false, true, false});
  EXPECT_EQ(t.Evaluate(14 * kS)[0].to, Health::kLost);
  // Localized again, then stuck for 5 s.
  for (int s = 15; s <= 20; ++s) t.OnReport("r0", {s * kS, true, false, true});
  EXPECT_EQ(t.Evaluate(19 * kS)[0].to, Health::kOk);
  EXPECT_EQ(t.Evaluate(20 * kS)[0].to, Health::kStuck);
  t.OnReport("r0", {10 * kS, true, false, false});  // a late old packet changes nothing
  EXPECT_TRUE(t.Evaluate(20 * kS).empty());
  EXPECT_EQ(t.HealthOf("nobody"), Health::kSilent);
  EXPECT_EQ(t.LastSeen("r0"), 20 * kS);
}

}  // namespace
}  // namespace sonarfleet::fleet
