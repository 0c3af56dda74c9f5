// Laser presets and simulated scans: beam geometry in a square room, glass, no-return
// values, noise statistics and determinism.
#include "core/sensors/laser_model.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

namespace sonarfleet::sensors {
namespace {

constexpr double kRes = 0.05;
constexpr double kDeg = M_PI / 180.0;

// A 4 m x 4 m room with walls on the border cells: inner faces at 0.05 and 3.95.
RangeScene SquareRoom(std::vector<Segment> segments = {}) {
  grid::GridGeometry g;
  g.resolution_m = kRes;
  g.width = 80;
  g.height = 80;
  grid::OccupancyGrid occ(g);
  for (int cy = 0; cy < g.height; ++cy)
    for (int cx = 0; cx < g.width; ++cx) {
      const bool wall = cx == 0 || cy == 0 || cx == g.width - 1 || cy == g.height - 1;
      occ.SetProbability(cx, cy, wall ? 0.99 : 0.01);
    }
  return RangeScene(grid::DistanceField(occ), std::move(segments));
}

TEST(LaserPresetTest, UrgCovers240DegreesWith667Beams) {
  const auto o = LaserPreset("urg-04lx");
  ASSERT_TRUE(o.has_value());
  EXPECT_EQ(o->num_beams, 667);
  EXPECT_NEAR(o->angle_min_rad, -120.0 * kDeg, 1e-12);
  EXPECT_NEAR(o->angle_increment_rad, 0.36 * kDeg, 1e-12);
  // First to last beam spans 240 deg to within one increment, symmetric about the axis
  // to within one increment.
  const double span = (o->num_beams - 1) * o->angle_increment_rad;
  EXPECT_NEAR(span, 240.0 * kDeg, o->angle_increment_rad);
  const double last = o->angle_min_rad + span;
  EXPECT_NEAR(last, -o->angle_min_rad, o->angle_increment_rad);
  EXPECT_DOUBLE_EQ(o->range_min_m, 0.02);
  EXPECT_DOUBLE_EQ(o->range_max_m, 4.0);
  EXPECT_GT(o->range_noise_std_m, 0.0);
  EXPECT_DOUBLE_EQ(o->rate_hz, 10.0);
}

TEST(LaserPresetTest, RplidarCoversTheFullCircleWith360Beams) {
  const auto o = LaserPreset("rplidar");
  ASSERT_TRUE(o.has_value());
  EXPECT_EQ(o->num_beams, 360);
  EXPECT_NEAR(o->angle_increment_rad, 1.0 * kDeg, 1e-12);
  // 360 beams one degree apart: the full circle with no beam repeated.
  EXPECT_NEAR(o->num_beams * o->angle_increment_rad, 2 * M_PI, 1e-9);
  EXPECT_NEAR(o->angle_min_rad, -M_PI, 1e-12);
  EXPECT_DOUBLE_EQ(o->range_max_m, 6.0);
  EXPECT_GT(o->range_min_m, 0.0);
}

TEST(LaserPresetTest, UnknownNames) {
  EXPECT_FALSE(LaserPreset("").has_value());
  EXPECT_FALSE(LaserPreset("URG-04LX").has_value());
  EXPECT_FALSE(LaserPreset("velodyne").has_value());
}

TEST(SimulateLaserScanTest, SquareRoomRangesFollowTheBeamAngles) {
  // Laser at the room centre, heading 0.3 rad: beam i points at 0.3 + angle_min + i inc in
  // the map and meets the walls 1.95 / max(|cos|, |sin|) away. Noise is made small so the
  // tolerance (half a cell of ray casting + 5 noise std = 0.0255 m) catches a scan shifted
  // by one beam: within 10 deg of the corners a 1 deg shift changes the range by > 0.03 m.
  const RangeScene scene = SquareRoom();
  LaserModelOptions o = *LaserPreset("rplidar");
  o.range_noise_std_m = 1e-4;
  std::mt19937_64 rng(1);
  const geometry::Pose2 laser(2.0, 2.0, 0.3);
  const std::vector<float> ranges = SimulateLaserScan(scene, laser, o, rng);
  ASSERT_EQ(ranges.size(), 360u);
  for (int i = 0; i < o.num_beams; ++i) {
    const double a = laser.theta + o.angle_min_rad + i * o.angle_increment_rad;
    const double want = 1.95 / std::max(std::abs(std::cos(a)), std::abs(std::sin(a)));
    EXPECT_NEAR(ranges[i], want, 0.5 * kRes + 5 * o.range_noise_std_m) << "beam " << i;
  }
}

TEST(SimulateLaserScanTest, UrgBeamsAreCounterClockwiseFromAngleMin) {
  const RangeScene scene = SquareRoom();
  LaserModelOptions o = *LaserPreset("urg-04lx");
  o.range_noise_std_m = 1e-4;
  std::mt19937_64 rng(2);
  // 1 m from the +x wall face (x = 3.95), facing it: the central beam (333, at 0 deg) reads
  // 1 m, beam 83 (at -90.12 deg) 1.95 m to the y = 0.05 wall.
  const std::vector<float> ranges = SimulateLaserScan(scene, geometry::Pose2(2.95, 2.0, 0.0), o, rng);
  ASSERT_EQ(ranges.size(), 667u);
  EXPECT_NEAR(ranges[333], 1.0, 0.5 * kRes + 5e-4);
  const double a83 = o.angle_min_rad + 83 * o.angle_increment_rad;
  EXPECT_NEAR(ranges[83], 1.95 / std::abs(std::sin(a83)), 0.5 * kRes + 5e-4);
  // Beam 0 points 120 deg clockwise: towards the lower-left, the y = 0.05 wall.
  EXPECT_NEAR(ranges[0], 1.95 / std::sin(60 * kDeg), 0.5 * kRes + 5e-4);
}

TEST(SimulateLaserScanTest, GlassIsInvisibleToTheLaser) {
  Segment glass;
  glass.a = {2.5, 1.0};
  glass.b = {2.5, 3.0};
  glass.laser_visible = false;
  Segment board = glass;
  board.laser_visible = true;
  LaserModelOptions o = *LaserPreset("rplidar");
  o.range_noise_std_m = 1e-4;
  const geometry::Pose2 laser(2.0, 2.0, 0.0);
  const int forward = 180;  // -pi + 180 deg = 0
  std::mt19937_64 rng(3);
  const std::vector<float> through = SimulateLaserScan(SquareRoom({glass}), laser, o, rng);
  EXPECT_NEAR(through[forward], 1.95, 0.5 * kRes + 5e-4);
  const std::vector<float> blocked = SimulateLaserScan(SquareRoom({board}), laser, o, rng);
  EXPECT_NEAR(blocked[forward], 0.5, 5e-4);
  // The sonar does see that glass.
  EXPECT_NEAR(SquareRoom({glass}).Cast(laser.translation(), 0.0, 6.0, SensorKind::kSonar).range_m, 0.5, 1e-12);
}

TEST(SimulateLaserScanTest, NoReturnReadsMaxRangePlusOne) {
  LaserModelOptions o = *LaserPreset("urg-04lx");
  o.range_max_m = 1.0;  // every wall is >= 1.95 m away
  std::mt19937_64 rng(4);
  const std::vector<float> ranges = SimulateLaserScan(SquareRoom(), geometry::Pose2(2.0, 2.0, 0.0), o, rng);
  for (float r : ranges) ASSERT_EQ(r, 2.0f);
  // Closer than range_min: also "no return".
  Segment pane;
  pane.a = {2.01, 1.0};
  pane.b = {2.01, 3.0};
  pane.laser_visible = true;
  o = *LaserPreset("urg-04lx");  // range_min 0.02 > 0.01
  const std::vector<float> close = SimulateLaserScan(SquareRoom({pane}), geometry::Pose2(2.0, 2.0, 0.0), o, rng);
  EXPECT_EQ(close[333], static_cast<float>(o.range_max_m + 1.0));
}

TEST(SimulateLaserScanTest, ReadingsStayWithinTheSensorRange) {
  // Noise is clamped to [range_min, range_max]: a wall 1 cm inside max range never reads
  // beyond it, however large the noise.
  LaserModelOptions o = *LaserPreset("rplidar");
  o.range_max_m = 1.96;
  o.range_noise_std_m = 0.2;
  std::mt19937_64 rng(5);
  for (int k = 0; k < 20; ++k) {
    for (float r : SimulateLaserScan(SquareRoom(), geometry::Pose2(2.0, 2.0, 0.0), o, rng)) {
      const bool no_return = r == static_cast<float>(o.range_max_m + 1.0);
      if (!no_return) {
        ASSERT_GE(r, static_cast<float>(o.range_min_m));
        ASSERT_LE(r, static_cast<float>(o.range_max_m));
      }
    }
  }
}

TEST(SimulateLaserScanTest, NoiseStatisticsOfOneBeam) {
  // Beam 180 of the rplidar at the wall 1.95 m ahead: mean within 5 std / sqrt(n) of the
  // noise-free cast, sample std within 5 std / sqrt(2 n) of range_noise_std_m. The float
  // storage adds ~1e-7 m, negligible.
  const RangeScene scene = SquareRoom();
  const LaserModelOptions o = *LaserPreset("rplidar");
  const geometry::Pose2 laser(2.0, 2.0, 0.0);
  const double r0 = scene.Cast(laser.translation(), 0.0, o.range_max_m, SensorKind::kLaser).range_m;
  std::mt19937_64 rng(6);
  const int n = 3000;
  double sum = 0, sum2 = 0;
  for (int k = 0; k < n; ++k) {
    const double e = SimulateLaserScan(scene, laser, o, rng)[180] - r0;
    sum += e;
    sum2 += e * e;
  }
  const double s = o.range_noise_std_m;
  const double mean = sum / n;
  EXPECT_NEAR(mean, 0.0, 5 * s / std::sqrt(n));
  EXPECT_NEAR(std::sqrt(sum2 / n - mean * mean), s, 5 * s / std::sqrt(2.0 * n));
}

TEST(SimulateLaserScanTest, IgnoresItsOwnDiscAndSeesOthers) {
  RangeScene scene = SquareRoom();
  scene.SetDiscs({Disc{{2.6, 2.0}, 0.1, 1}});
  LaserModelOptions o = *LaserPreset("rplidar");
  o.range_noise_std_m = 1e-4;
  std::mt19937_64 rng(7);
  const geometry::Pose2 laser(2.0, 2.0, 0.0);
  EXPECT_NEAR(SimulateLaserScan(scene, laser, o, rng)[180], 0.5, 5e-4);
  EXPECT_NEAR(SimulateLaserScan(scene, laser, o, rng, 1)[180], 1.95, 0.5 * kRes + 5e-4);
}

TEST(SimulateLaserScanTest, DeterministicForASeed) {
  const RangeScene scene = SquareRoom();
  const LaserModelOptions o = *LaserPreset("urg-04lx");
  std::mt19937_64 a(11), b(11), c(12);
  const geometry::Pose2 laser(1.3, 2.2, -0.4);
  EXPECT_EQ(SimulateLaserScan(scene, laser, o, a), SimulateLaserScan(scene, laser, o, b));
  EXPECT_NE(SimulateLaserScan(scene, laser, o, a), SimulateLaserScan(scene, laser, o, c));
}

}  // namespace
}  // namespace sonarfleet::sensors
