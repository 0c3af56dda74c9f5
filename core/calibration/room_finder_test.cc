#include "core/calibration/room_finder.h"

#include <gtest/gtest.h>

#include <cmath>

namespace sonarfleet::calibration {
namespace {

constexpr double kDeg = M_PI / 180.0;

// A 6 x 5 m room [0, 6] x [0, 5] turned by `axis` about the origin, seen by a 360 deg laser of
// 4 m range from `at` (room frame): beams beyond the range give no endpoint and clear nothing,
// as in the SLAM front end.
void LookAround(slam::GridLevel* level, const Eigen::Vector2d& at, double axis) {
  const Eigen::Vector2d lo(0, 0), hi(6, 5);
  auto to_map = [&](const Eigen::Vector2d& q) {
    return Eigen::Vector2d(std::cos(axis) * q.x() - std::sin(axis) * q.y(),
                           std::sin(axis) * q.x() + std::cos(axis) * q.y());
  };
  std::vector<Eigen::Vector2d> endpoints;
  for (int k = 0; k < 720; ++k) {
    const double a = k * 0.5 * kDeg;
    const Eigen::Vector2d d(std::cos(a), std::sin(a));
    double t = 1e9;
    if (d.x() > 1e-9) t = std::min(t, (hi.x() - at.x()) / d.x());
    if (d.x() < -1e-9) t = std::min(t, (lo.x() - at.x()) / d.x());
    if (d.y() > 1e-9) t = std::min(t, (hi.y() - at.y()) / d.y());
    if (d.y() < -1e-9) t = std::min(t, (lo.y() - at.y()) / d.y());
    if (t <= 4.0) endpoints.push_back(to_map(at + t * d));
  }
  // Integrate twice so the wall cells pass the occupied threshold.
  for (int i = 0; i < 3; ++i) ASSERT_TRUE(level->Integrate(to_map(at), endpoints));
}

TEST(RoomFinderTest, FarWallBeyondTheLaserIsOpenUntilTheRobotDrivesCloser) {
  slam::MultiResolutionGridOptions mo;
  slam::GridLevel level(0.05, mo);
  LookAround(&level, {1.2, 2.5}, 0.0);
  const RoomProbe first = ProbeRoom(level, {1.2, 2.5}, 0.0, {});
  EXPECT_FALSE(first.closed());
  EXPECT_FALSE(first.sides[0].wall);  // +x: the far wall is 4.8 m away, beyond 4 m
  EXPECT_TRUE(first.sides[1].wall);
  EXPECT_TRUE(first.sides[2].wall);
  EXPECT_TRUE(first.sides[3].wall);
  EXPECT_NEAR(first.sides[2].distance_m, 1.2, 0.06);
  EXPECT_NEAR(first.sides[1].distance_m, 2.5, 0.06);

  LookAround(&level, {3.0, 2.5}, 0.0);
  const RoomProbe second = ProbeRoom(level, {3.0, 2.5}, 0.0, {});
  ASSERT_TRUE(second.closed());
  const RoomBox box = RoomInterior(second, {3.0, 2.5}, 0.0, 0.025);
  // Within a cell of the true interior.
  EXPECT_NEAR(box.min.x(), 0.0, 0.06);
  EXPECT_NEAR(box.min.y(), 0.0, 0.06);
  EXPECT_NEAR(box.max.x(), 6.0, 0.06);
  EXPECT_NEAR(box.max.y(), 5.0, 0.06);
}

TEST(RoomFinderTest, ATurnedRoomIsFoundInItsOwnFrame) {
  const double axis = 20 * kDeg;
  slam::MultiResolutionGridOptions mo;
  slam::GridLevel level(0.05, mo);
  LookAround(&level, {3.0, 2.5}, axis);
  const Eigen::Vector2d at_map(std::cos(axis) * 3.0 - std::sin(axis) * 2.5, std::sin(axis) * 3.0 + std::cos(axis) * 2.5);
  const RoomProbe probe = ProbeRoom(level, at_map, axis, {});
  ASSERT_TRUE(probe.closed());
  const RoomBox box = RoomInterior(probe, at_map, axis, 0.05);
  // The grid is map-aligned: a turned wall's cells stick out by up to a cell diagonal.
  EXPECT_NEAR(box.min.x(), 0.0, 0.1);
  EXPECT_NEAR(box.min.y(), 0.0, 0.1);
  EXPECT_NEAR(box.max.x(), 6.0, 0.1);
  EXPECT_NEAR(box.max.y(), 5.0, 0.1);
}

TEST(RoomFinderTest, DominantWallAxisIsModuloNinetyDegrees) {
  auto line = [](double normal_deg, double length, int inliers) {
    Line2 l;
    l.normal = Eigen::Vector2d(std::cos(normal_deg * kDeg), std::sin(normal_deg * kDeg));
    l.a = Eigen::Vector2d(0, 0);
    l.b = Eigen::Vector2d(length, 0);
    l.num_inliers = inliers;
    return l;
  };
  EXPECT_FALSE(DominantWallAxis({}).has_value());
  auto a = DominantWallAxis({line(10, 3, 100), line(100, 2, 80), line(-170, 3, 100), line(-80, 2, 80)});
  ASSERT_TRUE(a.has_value());
  EXPECT_NEAR(*a / kDeg, 10.0, 1e-9);
  // A short line off the others barely moves it.
  auto b = DominantWallAxis({line(-30, 3, 100), line(60, 3, 100), line(0, 0.3, 12)});
  ASSERT_TRUE(b.has_value());
  EXPECT_NEAR(*b / kDeg, -30.0, 0.5);
}

}  // namespace
}  // namespace sonarfleet::calibration
