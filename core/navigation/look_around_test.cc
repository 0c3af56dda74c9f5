// The look-around at the start of a covering drive: turns on the spot until it has turned
// the full angle (as measured), then hands over for good.
#include "core/navigation/look_around.h"

#include <gtest/gtest.h>

#include <cmath>

namespace sonarfleet::navigation {
namespace {

TEST(LookAround, TurnsOnTheSpotUntilItHasTurnedTheFullAngle) {
  LookAround look({2.0 * M_PI, 0.6});
  kinematics::Twist cmd;
  double measured = 0.0;  // the robot reaches the commanded rate after the first step
  int steps = 0;
  while (look.Step(measured, 0.05, &cmd)) {
    EXPECT_EQ(cmd.v_mps, 0.0);
    EXPECT_EQ(cmd.omega_radps, 0.6);
    measured = cmd.omega_radps;
    ASSERT_LT(++steps, 1000);
  }
  EXPECT_NEAR(steps, 2.0 * M_PI / (0.6 * 0.05) + 1, 1.0);
  EXPECT_FALSE(look.Step(0.6, 0.05, &cmd)) << "done for good";
  // Held back (not turning): it keeps asking, and time alone does not count.
  LookAround held({1.0, 0.6});
  for (int i = 0; i < 100; ++i) ASSERT_TRUE(held.Step(0.0, 0.05, &cmd));
  EXPECT_FALSE(LookAround({0.0, 0.6}).Step(0.0, 0.05, &cmd)) << "0: no look-around";
}

}  // namespace
}  // namespace sonarfleet::navigation
