#include "core/calibration/line_extraction.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include <Eigen/Geometry>

#include "core/common/testing/room_scan.h"

namespace sonarfleet::calibration {
namespace {

// A scan inside the rectangle [0, w] x [0, h].
sensors::LaserScan RoomScan(const geometry::Pose2& laser, double w, double h, double noise_m, uint64_t seed) {
  return testing_support::RoomScan(laser, {0.0, 0.0}, {w, h}, noise_m, seed);
}

TEST(LineExtractionTest, FindsTheWallsOfARoomWithTheirOffsets) {
  // Laser at (1.5, 1.0) facing +x in a 4 x 3 m room: the walls x = 4 (2.5 m ahead),
  // y = 0 (1 m to the right), y = 3 (2 m to the left) are in view; x = 0 is behind.
  const sensors::LaserScan scan = RoomScan({1.5, 1.0, 0.0}, 4.0, 3.0, 0.01, 3);
  const std::vector<Line2> lines = ExtractLines(ScanPoints(scan), {});
  ASSERT_GE(lines.size(), 3u);
  struct Expected {
    Eigen::Vector2d n;
    double d;
  };
  const std::vector<Expected> walls = {{{1, 0}, 2.5}, {{0, -1}, 1.0}, {{0, 1}, 2.0}};
  for (const Expected& w : walls) {
    bool found = false;
    for (const Line2& l : lines) {
      if (l.normal.dot(w.n) < std::cos(0.5 * M_PI / 180.0)) continue;
      found = true;
      // Hundreds of points with 1 cm noise: offset to a few mm, direction to a fraction
      // of a degree.
      EXPECT_NEAR(l.offset_m, w.d, 0.005);
      EXPECT_GT(l.num_inliers, 50);
      EXPECT_LT(l.rms_m, 0.015);
    }
    EXPECT_TRUE(found) << "wall n=(" << w.n.transpose() << ") d=" << w.d;
  }
  const auto dominant = DominantLine(lines);
  ASSERT_TRUE(dominant.has_value());
  EXPECT_EQ(dominant->num_inliers, lines.front().num_inliers);
  // The nearest wall (1 m) gets the densest points: it is the dominant one.
  EXPECT_GT(dominant->normal.dot(Eigen::Vector2d(0, -1)), 0.99);
}

TEST(LineExtractionTest, CornersSplitAndEndpointsLieOnTheWalls) {
  const sensors::LaserScan scan = RoomScan({1.0, 1.0, M_PI / 4}, 4.0, 3.0, 0.0, 1);
  const std::vector<Line2> lines = ExtractLines(ScanPoints(scan), {});
  ASSERT_GE(lines.size(), 2u);
  for (const Line2& l : lines) {
    // Every line is one of the axis-aligned walls (in the room frame), not a chord
    // across a corner.
    const Eigen::Vector2d n = Eigen::Rotation2Dd(M_PI / 4) * l.normal;
    EXPECT_GT(std::max(std::abs(n.x()), std::abs(n.y())), 0.9999);
    EXPECT_NEAR(l.normal.dot(l.a), l.offset_m, 1e-6);
    EXPECT_NEAR(l.normal.dot(l.b), l.offset_m, 1e-6);
    EXPECT_LT(l.rms_m, 0.002);
  }
}

TEST(LineExtractionTest, NothingFromAnEmptyOrScatteredScan) {
  sensors::LaserScan empty = RoomScan({20.0, 15.0, 0.0}, 40.0, 30.0, 0.0, 1);  // all beyond range
  EXPECT_TRUE(ExtractLines(ScanPoints(empty), {}).empty());
  EXPECT_FALSE(DominantLine({}).has_value());
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(-3.0, 3.0);
  std::vector<Eigen::Vector2d> scattered;
  for (int i = 0; i < 300; ++i) scattered.emplace_back(u(rng), u(rng));
  EXPECT_TRUE(ExtractLines(scattered, {}).empty());
}

TEST(LineExtractionTest, TransformLineMovesNormalAndOffset) {
  Line2 l;
  l.normal = {1, 0};
  l.offset_m = 2.0;  // x = 2 in the laser frame
  l.a = {2, -1};
  l.b = {2, 1};
  // Laser 0.05 m ahead of the base, turned by 90 deg: the wall is at y = 2 in the base
  // frame... plus the mount offset along x, which does not change y.
  const Line2 base = TransformLine(l, {0.05, 0.0, M_PI / 2});
  EXPECT_NEAR(base.normal.x(), 0.0, 1e-12);
  EXPECT_NEAR(base.normal.y(), 1.0, 1e-12);
  EXPECT_NEAR(base.offset_m, 2.0, 1e-12);
  // A frame beyond the line flips the normal so that it points away from its origin.
  const Line2 beyond = TransformLine(l, {-3.0, 0.0, 0.0});
  EXPECT_NEAR(beyond.normal.x(), -1.0, 1e-12);
  EXPECT_NEAR(beyond.offset_m, 1.0, 1e-12);
}

}  // namespace
}  // namespace sonarfleet::calibration
