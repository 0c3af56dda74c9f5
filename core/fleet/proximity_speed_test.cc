// The speed cap near other robots: near and ahead only, off at max_v_mps <= 0.
#include "core/fleet/proximity_speed.h"

#include <gtest/gtest.h>

#include <cmath>

namespace sonarfleet::fleet {
namespace {

TEST(ProximitySpeedCap, NearAndAheadOnly) {
  const ProximitySpeedOptions o;  // 0.25 m/s within 1.2 m, ahead within 110 deg
  const geometry::Pose2 pose(1.0, 1.0, M_PI / 2);  // facing +y
  EXPECT_EQ(ProximitySpeedCap(pose, {}, o), 0.0) << "alone: no cap";
  EXPECT_EQ(ProximitySpeedCap(pose, {{1.0, 1.0}}, o), 0.0) << "its own position (the server passes every robot)";
  EXPECT_EQ(ProximitySpeedCap(pose, {{1.0, 2.0}}, o), 0.25) << "1 m ahead";
  EXPECT_EQ(ProximitySpeedCap(pose, {{0.0, 1.0}}, o), 0.25) << "1 m to the left, abeam";
  EXPECT_EQ(ProximitySpeedCap(pose, {{1.0, 0.2}}, o), 0.0) << "behind: it drives away";
  EXPECT_EQ(ProximitySpeedCap(pose, {{1.0, 2.5}}, o), 0.0) << "1.5 m ahead: not near";
  EXPECT_EQ(ProximitySpeedCap(pose, {{1.0, 0.2}, {3.0, 3.0}, {1.3, 1.8}}, o), 0.25) << "any one of them";
  ProximitySpeedOptions off = o;
  off.max_v_mps = 0.0;
  EXPECT_EQ(ProximitySpeedCap(pose, {{1.0, 2.0}}, off), 0.0);
}

}  // namespace
}  // namespace sonarfleet::fleet
