// Trajectory lookup: exact poses, SE(2) interpolation (also across +-pi), ends and gaps.
#include "core/mapping/trajectory.h"

#include <gtest/gtest.h>

#include <cmath>

namespace sonarfleet::mapping {
namespace {

TEST(TrajectoryTest, EmptyHasNoPose) {
  const Trajectory t;
  EXPECT_FALSE(t.At(0).has_value());
  EXPECT_DOUBLE_EQ(t.LengthM(), 0.0);
}

TEST(TrajectoryTest, InterpolatesTranslationAndHeading) {
  // Straight drive along x at constant heading: linear in time.
  const Trajectory t({{0, {0.0, 0.0, 0.3}}, {100000, {1.0, 0.0, 0.3}}});
  const auto mid = t.At(25000);
  ASSERT_TRUE(mid.has_value());
  EXPECT_NEAR(mid->x, 0.25, 1e-12);
  EXPECT_NEAR(mid->y, 0.0, 1e-12);
  EXPECT_NEAR(mid->theta, 0.3, 1e-12);
  EXPECT_NEAR(t.LengthM(), 1.0, 1e-12);
  // Exact stamps give the stored poses.
  EXPECT_NEAR(t.At(100000)->x, 1.0, 1e-12);
}

TEST(TrajectoryTest, HeadingTakesTheShortWayAcrossPi) {
  const Trajectory t({{0, {0.0, 0.0, M_PI - 0.1}}, {1000, {0.0, 0.0, -M_PI + 0.1}}});
  const auto mid = t.At(500);
  ASSERT_TRUE(mid.has_value());
  EXPECT_NEAR(std::abs(geometry::NormalizeAngle(mid->theta - M_PI)), 0.0, 1e-9);
}

TEST(TrajectoryTest, EndsAndGaps) {
  TrajectoryOptions o;
  o.max_gap_s = 0.5;
  o.max_extrapolation_s = 0.05;
  const Trajectory t({{1000000, {0, 0, 0}}, {1200000, {1, 0, 0}}, {3000000, {2, 0, 0}}}, o);
  EXPECT_TRUE(t.At(1000000 - 40000).has_value());   // 40 ms early: the first pose
  EXPECT_FALSE(t.At(1000000 - 60000).has_value());  // 60 ms early: none
  EXPECT_TRUE(t.At(3000000 + 40000).has_value());
  EXPECT_FALSE(t.At(3000000 + 60000).has_value());
  EXPECT_TRUE(t.At(1100000).has_value());
  EXPECT_FALSE(t.At(2000000).has_value());  // inside the 1.8 s gap
}

}  // namespace
}  // namespace sonarfleet::mapping

namespace sonarfleet::mapping {
namespace {

TEST(CoveringGeometryTest, CoversThePosesAndTheReachOnTheResolutionGrid) {
  const Trajectory t({{0, {1.02, -0.5, 0.0}}, {1000000, {3.0, 2.01, 1.0}}});
  const grid::GridGeometry g = CoveringGeometry(t, 1.0, 0.1);
  EXPECT_NEAR(g.origin.x, 0.0, 1e-9);
  EXPECT_NEAR(g.origin.y, -1.5, 1e-9);
  EXPECT_GE(g.origin.x + g.width_m(), 4.0 - 1e-9);
  EXPECT_GE(g.origin.y + g.height_m(), 3.01 - 1e-9);
  EXPECT_LE(g.origin.x + g.width_m(), 4.1 + 1e-9);
}

TEST(SpacedPositionsTest, KeepsOnePositionPerSpacingAlongThePath) {
  const std::vector<geometry::StampedPose> poses = {
      {0, {0.0, 0.0, 0.0}}, {1, {0.1, 0.0, 0.0}}, {2, {0.3, 0.0, 0.0}}, {3, {0.4, 0.0, 0.0}}, {4, {0.6, 0.0, 0.0}}};
  const auto kept = SpacedPositions(poses, 0.25);
  ASSERT_EQ(kept.size(), 3u);
  EXPECT_DOUBLE_EQ(kept[1].x(), 0.3);
  EXPECT_DOUBLE_EQ(kept[2].x(), 0.6);
  EXPECT_TRUE(SpacedPositions({}, 0.25).empty());
}

}  // namespace
}  // namespace sonarfleet::mapping
