#include "core/calibration/sonar_observations.h"

#include <gtest/gtest.h>

#include <cmath>

#include "core/common/testing/room_scan.h"

namespace sonarfleet::calibration {
namespace {

// A scan of the walls x = +-2, y = +-2 from a robot at `base` (laser on the centre).
sensors::LaserScan Scan(const geometry::Pose2& base, int64_t utime) {
  sensors::LaserScan s = testing_support::RoomScan(base, {-2.0, -2.0}, {2.0, 2.0}, 0.0, 1, 10.0);
  s.utime = utime;
  return s;
}

TEST(SonarObservationsTest, LinesMovedToTheFiringInstantAndWallsBehindFromTheMap) {
  // The robot turns in place at the centre at 1 rad/s; scans every 100 ms, one sonar
  // reading 25 ms after each scan.
  std::vector<sensors::LaserScan> scans;
  std::vector<sensors::SonarScan> sonar;
  std::vector<geometry::StampedPose> poses;
  for (int k = 0; k <= 70; ++k) {
    const int64_t t = k * 100000;
    scans.push_back(Scan({0.0, 0.0, 0.1 * k}, t));
    sensors::SonarScan s;
    s.utime = t + 25000;
    s.readings.push_back({0, 2.0, sensors::SonarStatus::kValid, t + 25000});
    s.readings.push_back({1, 4.0, sensors::SonarStatus::kNoEcho, t + 25000});  // not used
    sonar.push_back(s);
  }
  for (int k = 0; k <= 700; ++k) poses.push_back({k * 10000, geometry::Pose2(0.0, 0.0, 0.01 * k)});
  sensors::SonarScan late;  // no scan within 60 ms
  late.readings.push_back({0, 2.0, sensors::SonarStatus::kValid, 9000000});
  sonar.push_back(late);
  const SonarDataset d = BuildSonarObservations(scans, sonar, poses, poses, {});
  EXPECT_EQ(d.num_scans, 71);
  EXPECT_EQ(d.num_readings, 72);
  EXPECT_EQ(d.num_without_scan, 1);
  EXPECT_EQ(d.num_without_pose, 1);  // the last reading is after the end of the track
  ASSERT_EQ(d.walls.size(), 4u);
  ASSERT_EQ(d.observations.size(), 70u);
  for (const SonarObservation& ob : d.observations) {
    // Every wall of the square room is there, at 2 m, in the base frame at the firing
    // time: normals at multiples of 90 deg from the world's axes, turned by -theta(t).
    ASSERT_EQ(ob.lines.size(), 4u) << ob.utime;
    const double theta = 1e-6 * ob.utime;
    for (const Line2& l : ob.lines) {
      EXPECT_NEAR(l.offset_m, 2.0, 0.003);
      const double world = std::atan2(l.normal.y(), l.normal.x()) + theta;
      const double off = std::remainder(world, M_PI / 2);
      EXPECT_NEAR(off, 0.0, 0.2 * M_PI / 180.0) << "motion between scan and reading not compensated";
    }
    int from_map = 0;
    for (const Line2& l : ob.lines) from_map += l.std_m > 0.0;
    EXPECT_GE(from_map, 1);  // the wall behind the 240 deg laser
  }
}

}  // namespace
}  // namespace sonarfleet::calibration
