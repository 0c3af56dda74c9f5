// Obstacles known without the sonars: the map's occupied cells and other robots' outlines,
// in the base frame.
#include "core/control/known_obstacles.h"

#include <gtest/gtest.h>

#include <cmath>

#include "core/common/testing/test_grids.h"

namespace sonarfleet::control {
namespace {

TEST(KnownObstaclesTest, MapObstaclesNearAreOccupiedCellsInTheBaseFrame) {
  grid::OccupancyGrid map = testing_support::FreeGrid(40, 40, 0.1);
  map.SetProbability(25, 20, 0.99);  // covers x 2.5..2.6, y 2.0..2.1
  map.SetProbability(39, 39, 0.99);  // far away
  const auto pts = MapObstaclesNear(map, {2.05, 2.05, M_PI / 2}, 1.0);
  ASSERT_EQ(pts.size(), 1u);
  EXPECT_NEAR((pts[0] - Eigen::Vector2d(0.0, -0.45)).norm(), 0.0, 1e-9) << "its near side, 0.45 m to the right";
  // Seen diagonally, the nearest corner.
  const auto diagonal = MapObstaclesNear(map, {2.0, 1.5, 0.0}, 1.0);
  ASSERT_EQ(diagonal.size(), 1u);
  EXPECT_NEAR((diagonal[0] - Eigen::Vector2d(0.5, 0.5)).norm(), 0.0, 1e-9);
}

TEST(KnownObstaclesTest, RobotOutlineNearIsFootprintPointsInTheBaseFrame) {
  // A robot of radius 0.2 m centred 1 m to the left of one at (1, 1) facing +y.
  const geometry::Pose2 pose(1.0, 1.0, M_PI / 2);
  const auto pts = RobotOutlineNear({0.0, 1.0}, 0.2, pose, 0.17, 1.5, 0.03);
  ASSERT_GE(pts.size(), 40u) << "2 pi 0.2 / 0.03 points";
  double nearest = HUGE_VAL;
  for (const Eigen::Vector2d& p : pts) {
    EXPECT_NEAR((p - Eigen::Vector2d(0.0, 1.0)).norm(), 0.2, 1e-9) << "on the outline, in the base frame";
    nearest = std::min(nearest, p.norm());
  }
  EXPECT_NEAR(nearest, 0.8, 1e-9);
  // Only the points within reach; none of a robot out of reach.
  for (const Eigen::Vector2d& p : RobotOutlineNear({0.0, 1.0}, 0.2, pose, 0.17, 0.9)) EXPECT_LE(p.norm(), 0.9);
  EXPECT_TRUE(RobotOutlineNear({5.0, 5.0}, 0.2, pose, 0.17, 1.5).empty());
  // Two estimates that overlap: the points inside this robot's own footprint are left out.
  const auto overlap = RobotOutlineNear({1.0, 1.25}, 0.2, pose, 0.17, 1.5);
  ASSERT_FALSE(overlap.empty());
  for (const Eigen::Vector2d& p : overlap) EXPECT_GE(p.norm(), 0.17);
}

}  // namespace
}  // namespace sonarfleet::control
