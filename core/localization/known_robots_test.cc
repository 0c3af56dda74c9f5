#include "core/localization/known_robots.h"

#include <gtest/gtest.h>

#include <cmath>

namespace sonarfleet::localization {
namespace {

constexpr double kHalfAngle = 15.0 * M_PI / 180.0;
const geometry::Pose2 kSensor(1.0, 2.0, M_PI / 2);  // facing +y

// A robot of radius 0.15 m at (dx along the cone's axis, dy to its left) from the sensor.
std::vector<KnownRobot> At(double ahead, double left) { return {{{1.0 - left, 2.0 + ahead}, 0.15}}; }

TEST(EchoFromKnownRobot, AnEchoFromTheNearSideOfARobotAhead) {
  EXPECT_TRUE(EchoFromKnownRobot(kSensor, kHalfAngle, 1.35, At(1.5, 0.0), 0.3));
  EXPECT_TRUE(EchoFromKnownRobot(kSensor, kHalfAngle, 1.1, At(1.5, 0.0), 0.3));
  EXPECT_FALSE(EchoFromKnownRobot(kSensor, kHalfAngle, 0.9, At(1.5, 0.0), 0.3)) << "something closer than the robot";
  EXPECT_FALSE(EchoFromKnownRobot(kSensor, kHalfAngle, 2.5, At(1.5, 0.0), 0.3)) << "something behind it";
}

TEST(EchoFromKnownRobot, OnlyARobotInsideTheCone) {
  // At 1.5 m, the cone is 0.40 m wide to each side; the footprint adds its 0.15 m.
  EXPECT_TRUE(EchoFromKnownRobot(kSensor, kHalfAngle, 1.4, At(1.5, 0.5), 0.3));
  EXPECT_FALSE(EchoFromKnownRobot(kSensor, kHalfAngle, 1.4, At(1.5, 0.8), 0.3));
  EXPECT_FALSE(EchoFromKnownRobot(kSensor, kHalfAngle, 1.4, At(-1.5, 0.0), 0.3)) << "behind the sensor";
}

TEST(EchoFromKnownRobot, TheNearestOfSeveralAndNoneWithoutRobots) {
  std::vector<KnownRobot> two = At(3.0, 2.0);
  two.push_back(At(2.0, 0.1).front());
  EXPECT_TRUE(EchoFromKnownRobot(kSensor, kHalfAngle, 1.85, two, 0.3));
  EXPECT_FALSE(EchoFromKnownRobot(kSensor, kHalfAngle, 1.85, {}, 0.3));
  EXPECT_TRUE(EchoFromKnownRobot(kSensor, kHalfAngle, 0.05, At(0.1, 0.0), 0.3)) << "touching";
}

}  // namespace
}  // namespace sonarfleet::localization
