#include "core/sensors/virtual_sonar.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

namespace sonarfleet::sensors {
namespace {

using geometry::Pose2;

// Axis-aligned room: walls at x = kXMin, kXMax and y = kYMin, kYMax (m).
constexpr double kXMin = -3.0, kXMax = 2.0, kYMin = -2.5, kYMax = 1.5;

// Distance from o along angle a to the room's wall (exact ray-box intersection).
double BoxRange(const Eigen::Vector2d& o, double a) {
  const double dx = std::cos(a), dy = std::sin(a);
  double t = std::numeric_limits<double>::infinity();
  if (dx > 1e-12) t = std::min(t, (kXMax - o.x()) / dx);
  if (dx < -1e-12) t = std::min(t, (kXMin - o.x()) / dx);
  if (dy > 1e-12) t = std::min(t, (kYMax - o.y()) / dy);
  if (dy < -1e-12) t = std::min(t, (kYMin - o.y()) / dy);
  return t;
}

LaserScan RoomScan(const Pose2& mount, double angle_min, double increment, int n, double range_max) {
  LaserScan scan;
  scan.utime = 123456;
  scan.mount = mount;
  scan.angle_min_rad = angle_min;
  scan.angle_increment_rad = increment;
  scan.range_min_m = 0.01;
  scan.range_max_m = range_max;
  for (int i = 0; i < n; ++i) {
    const double r = BoxRange(mount.translation(), mount.theta + angle_min + increment * i);
    scan.ranges.push_back(r > range_max ? static_cast<float>(range_max + 1) : static_cast<float>(r));
  }
  return scan;
}

// The 8-sonar ring of config/robots/reference.yaml.
std::vector<VirtualSonarMount> Ring() {
  std::vector<VirtualSonarMount> ring;
  for (int i = 0; i < 8; ++i) {
    const double a = i * M_PI / 4;
    ring.push_back({i, Pose2(0.15 * std::cos(a), 0.15 * std::sin(a), a)});
  }
  return ring;
}

SonarModelOptions Sonar() {
  SonarModelOptions o;
  o.half_angle_rad = 15.0 * M_PI / 180;
  o.min_range_m = 0.02;
  o.max_range_m = 4.0;
  return o;
}

// Independent reference: the nearest wall inside the cone, swept finely from the sonar.
double ConeNearest(const Pose2& sonar, double half_angle) {
  double best = std::numeric_limits<double>::infinity();
  for (int k = 0; k <= 2000; ++k) {
    const double a = sonar.theta - half_angle + 2 * half_angle * k / 2000.0;
    best = std::min(best, BoxRange(sonar.translation(), a));
  }
  return best;
}

const SonarMeasurement* Find(const SonarScan& scan, int index) {
  for (const auto& r : scan.readings)
    if (r.index == index) return &r;
  return nullptr;
}

TEST(VirtualSonar, FullCircleLaserGivesEverySonarItsNearestConeReturn) {
  const LaserScan laser = RoomScan(Pose2(0.05, 0, 0), -M_PI, M_PI / 360, 720, 80.0);
  const SonarScan scan = VirtualSonarScan(laser, Ring(), Sonar(), {});
  ASSERT_EQ(scan.readings.size(), 8u);
  EXPECT_EQ(scan.utime, 123456);
  for (const auto& m : Ring()) {
    const SonarMeasurement* r = Find(scan, m.index);
    ASSERT_NE(r, nullptr) << m.index;
    const double expected = ConeNearest(m.pose, Sonar().half_angle_rad);
    // Laser points on a wall <= 3.6 m away are 3.6 m * 0.5 deg = 3 cm apart: the nearest
    // sample is at most half of that farther than the true nearest point.
    ASSERT_LT(expected, 4.0) << m.index;
    EXPECT_EQ(r->status, SonarStatus::kValid) << m.index;
    EXPECT_NEAR(r->range_m, expected, 0.02) << m.index;
    EXPECT_GE(r->range_m, expected - 1e-6) << m.index;
    EXPECT_EQ(r->fired_utime, 123456);
  }
  // The front sonar faces the wall at x = 2 head on: 2 - 0.15.
  EXPECT_NEAR(Find(scan, 0)->range_m, 1.85, 1e-4);
}

TEST(VirtualSonar, HalfCircleLaserLeavesRearAndSideSonarsWithoutAReading) {
  double inc = M_PI / 180;
  const LaserScan laser = RoomScan(Pose2(), -M_PI / 2, inc, 181, 80.0);
  const SonarScan scan = VirtualSonarScan(laser, Ring(), Sonar(), {});
  // Front (0) and the +-45 deg sonars (1, 7) are inside the 180 deg view; the side sonars'
  // cones (2, 6) are half behind it and the rear ones (3, 4, 5) entirely.
  ASSERT_EQ(scan.readings.size(), 3u);
  EXPECT_NE(Find(scan, 0), nullptr);
  EXPECT_NE(Find(scan, 1), nullptr);
  EXPECT_NE(Find(scan, 7), nullptr);
  const auto ring = Ring();
  EXPECT_NEAR(LaserConeCoverage(laser, ring[4].pose, Sonar(), {}), 0.0, 1e-12);
  const double side = LaserConeCoverage(laser, ring[2].pose, Sonar(), {});
  EXPECT_GT(side, 0.3);
  EXPECT_LT(side, 0.7);
  // Accepting half-covered cones is an option.
  VirtualSonarOptions loose;
  loose.min_cone_coverage = 0.4;
  EXPECT_EQ(VirtualSonarScan(laser, Ring(), Sonar(), loose).readings.size(), 5u);
}

TEST(VirtualSonar, NoEchoOnlyWhenTheLaserSawTheWholeConeFree) {
  // Open space: every beam without a return.
  LaserScan laser = RoomScan(Pose2(), -M_PI, M_PI / 180, 360, 80.0);
  for (float& r : laser.ranges) r = 81.0f;
  SonarScan scan = VirtualSonarScan(laser, Ring(), Sonar(), {});
  ASSERT_EQ(scan.readings.size(), 8u);
  for (const auto& r : scan.readings) {
    EXPECT_EQ(r.status, SonarStatus::kNoEcho);
    EXPECT_DOUBLE_EQ(r.range_m, 4.0);
  }
  // A laser that reaches only 2 m cannot tell a free cone from one with a wall at 3 m.
  laser.range_max_m = 2.0;
  for (float& r : laser.ranges) r = 3.0f;
  EXPECT_TRUE(VirtualSonarScan(laser, Ring(), Sonar(), {}).readings.empty());
  // A return nearer than the blanking distance reads as too close; invalid rays (0) are ignored.
  laser = RoomScan(Pose2(), -M_PI, M_PI / 180, 360, 80.0);
  laser.ranges[180] = 0.16f;  // straight ahead: 1 cm in front of the front sonar
  laser.ranges[181] = 0.0f;
  scan = VirtualSonarScan(laser, Ring(), Sonar(), {});
  ASSERT_NE(Find(scan, 0), nullptr);
  EXPECT_EQ(Find(scan, 0)->status, SonarStatus::kTooClose);
  EXPECT_DOUBLE_EQ(Find(scan, 0)->range_m, 0.02);
}

}  // namespace
}  // namespace sonarfleet::sensors
