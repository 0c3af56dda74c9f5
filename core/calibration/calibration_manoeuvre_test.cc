#include "core/calibration/calibration_manoeuvre.h"

#include <gtest/gtest.h>

#include <cmath>

namespace sonarfleet::calibration {
namespace {

// Follows the manoeuvre with a robot whose wheels are 5 % off what the commands assume,
// integrating the commanded twist scaled accordingly: the feedback must still get it to
// every goal and through every turn.
TEST(CalibrationManoeuvreTest, ReachesEveryGoalAndTurnsAsPlanned) {
  const auto steps = RoomManoeuvre({0.1, 0.1}, {5.9, 4.9}, 0.8);
  CalibrationManoeuvre m(steps, {});
  geometry::Pose2 pose(1.2, 2.5, 0.0);
  double turned = 0.0, travelled = 0.0;
  const double dt = 0.02;
  size_t reached = 0;
  int ticks = 0;
  for (; ticks < 200000 && !m.done(); ++ticks) {
    const size_t before = m.step();
    const kinematics::Twist t = m.Command(pose, dt);
    ASSERT_LE(std::abs(t.v_mps), 0.3 + 1e-9);
    pose = kinematics::IntegrateArc(pose, 1.05 * t.v_mps * dt, 0.95 * t.omega_radps * dt);
    turned += std::abs(0.95 * t.omega_radps * dt);
    travelled += std::abs(1.05 * t.v_mps * dt);
    if (m.step() != before && steps[before].kind == ManoeuvreStep::Kind::kGoTo) {
      EXPECT_LT((pose.translation() - steps[before].goal).norm(), 0.05);
      ++reached;
    }
    // Never closer than 0.5 m to the room's walls.
    EXPECT_GT(pose.x, 0.6);
    EXPECT_LT(pose.x, 5.4);
  }
  EXPECT_TRUE(m.done());
  EXPECT_DOUBLE_EQ(m.progress(), 1.0);
  EXPECT_EQ(reached, 11u);  // centre, 5 + 4 corners, centre
  // 4 full turns at the centre, 9 at the corners, plus turning towards goals.
  EXPECT_GT(turned, 26 * M_PI);
  EXPECT_GT(travelled, 2 * (4.2 + 3.2) * 2.0);
  const kinematics::Twist stop = m.Command(pose, dt);
  EXPECT_EQ(stop.v_mps, 0.0);
  EXPECT_EQ(stop.omega_radps, 0.0);
}

}  // namespace
}  // namespace sonarfleet::calibration
