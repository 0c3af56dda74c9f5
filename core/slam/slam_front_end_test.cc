#include "core/slam/slam_front_end.h"

#include <gtest/gtest.h>

#include <Eigen/LU>

#include <cmath>
#include <cstdio>
#include <limits>
#include <random>

#include "core/io/carmen_log.h"
#include "core/slam/testing/test_scenes.h"
#include "core/slam/trajectory_metrics.h"

namespace sonarfleet::slam {
namespace {

using geometry::Pose2;
constexpr double kDeg = M_PI / 180.0;

// A circle of radius 2.5 m in the feature room, 15 degrees of heading per scan (0.65 m):
// like the keyframed logs.
std::vector<Pose2> CirclePath(int n) {
  std::vector<Pose2> path;
  for (int k = 0; k < n; ++k) {
    const double phi = k * 15 * kDeg;
    path.emplace_back(2.5 * std::cos(phi), 2.5 * std::sin(phi), phi + M_PI / 2);
  }
  return path;
}

struct Drive {
  std::vector<Pose2> truth, odometry, estimate;
  std::vector<SlamUpdate> updates;
};

// Odometry with a systematic error (2 cm, 1 cm, 1.5 deg per step) plus noise.
Drive RunCircle(bool use_odometry, const Pose2& mount = {}) {
  const auto scene = testing::SceneWithWalls(testing::FeatureRoomWalls());
  std::mt19937_64 rng(21);
  std::normal_distribution<double> noise(0.0, 1.0);
  Drive d;
  d.truth = CirclePath(48);
  SlamFrontEnd slam;
  Pose2 odom(10, -3, 0.4);  // an arbitrary odometry frame
  for (size_t k = 0; k < d.truth.size(); ++k) {
    if (k > 0)
      odom = odom * Between(d.truth[k - 1], d.truth[k]) *
             Pose2(0.02 + 0.01 * noise(rng), 0.01 + 0.01 * noise(rng), (1.5 + 0.5 * noise(rng)) * kDeg);
    d.odometry.push_back(odom);
    const auto scan = testing::ScanAt(scene, d.truth[k], testing::TestLaser(), rng, mount);
    auto up = slam.AddScan(scan, use_odometry ? std::optional<Pose2>(odom) : std::nullopt);
    EXPECT_TRUE(up) << up.error();
    if (!up) break;
    d.estimate.push_back(up->pose);
    d.updates.push_back(*up);
  }
  EXPECT_EQ(slam.num_scans(), static_cast<int>(d.truth.size()));
  return d;
}

// With odometry as the prior the front end removes the odometry's drift: its 1-step error
// is below the laser noise + grid resolution (a fraction of a 5 cm cell), far below the
// odometry's 2.2 cm / 1.5 deg per step, and the whole 2 laps stay within a few cm.
TEST(SlamFrontEnd, CircleWithBiasedOdometry) {
  const Drive d = RunCircle(true);
  ASSERT_EQ(d.estimate.size(), d.truth.size());
  auto odo = ComputeRelativePoseError(d.odometry, d.truth, 1);
  auto rpe = ComputeRelativePoseError(d.estimate, d.truth, 1);
  auto ate = ComputeAbsoluteTrajectoryError(d.estimate, d.truth);
  ASSERT_TRUE(odo && rpe && ate);
  EXPECT_GT(odo->mean_rotation_deg, 1.2);
  EXPECT_LT(rpe->mean_translation_m, 0.012);
  EXPECT_LT(rpe->mean_rotation_deg, 0.3);
  EXPECT_LT(ate->rmse_m, 0.03);
  for (size_t k = 1; k < d.updates.size(); ++k) {
    EXPECT_FALSE(d.updates[k].degenerate) << k;
    EXPECT_FALSE(d.updates[k].poor) << k;
    EXPECT_GT(d.updates[k].covariance.determinant(), 0.0) << k;
  }
}

// No odometry: the constant-velocity prediction and the wider search are enough here.
TEST(SlamFrontEnd, CircleWithoutOdometry) {
  const Drive d = RunCircle(false);
  ASSERT_EQ(d.estimate.size(), d.truth.size());
  auto rpe = ComputeRelativePoseError(d.estimate, d.truth, 1);
  auto ate = ComputeAbsoluteTrajectoryError(d.estimate, d.truth);
  ASSERT_TRUE(rpe && ate);
  EXPECT_LT(rpe->mean_translation_m, 0.012);
  EXPECT_LT(rpe->mean_rotation_deg, 0.3);
  EXPECT_LT(ate->rmse_m, 0.03);
}

// A laser mounted off-centre and turned: the front end applies the mount, so the robot
// (not the laser) trajectory comes out right.
TEST(SlamFrontEnd, LaserMountIsApplied) {
  const Drive d = RunCircle(true, Pose2(0.2, -0.1, 0.3));
  auto rpe = ComputeRelativePoseError(d.estimate, d.truth, 1);
  ASSERT_TRUE(rpe);
  EXPECT_LT(rpe->mean_translation_m, 0.012);
  EXPECT_LT(rpe->mean_rotation_deg, 0.3);
}

TEST(SlamFrontEnd, MapUpdatesOnlyAfterEnoughMotion) {
  const auto scene = testing::SceneWithWalls(testing::FeatureRoomWalls());
  std::mt19937_64 rng(5);
  SlamFrontEndOptions o;
  SlamFrontEnd slam(o);
  const auto scan = testing::ScanAt(scene, Pose2(), testing::TestLaser(), rng);
  auto first = slam.AddScan(scan, Pose2());
  ASSERT_TRUE(first);
  EXPECT_TRUE(first->map_updated && first->first);
  for (int i = 0; i < 3; ++i) {
    auto same = slam.AddScan(testing::ScanAt(scene, Pose2(), testing::TestLaser(), rng), Pose2());
    ASSERT_TRUE(same);
    EXPECT_FALSE(same->map_updated);
  }
  const Pose2 moved(o.map_update_distance_m + 0.1, 0.0, 0.0);
  auto far = slam.AddScan(testing::ScanAt(scene, moved, testing::TestLaser(), rng), moved);
  ASSERT_TRUE(far);
  EXPECT_TRUE(far->map_updated);
  EXPECT_EQ(slam.num_map_updates(), 2);
}

TEST(SlamFrontEnd, BadInputIsRejectedOrCounted) {
  const auto scene = testing::SceneWithWalls(testing::FeatureRoomWalls());
  std::mt19937_64 rng(6);
  SlamFrontEnd slam;
  auto scan = testing::ScanAt(scene, Pose2(), testing::TestLaser(), rng);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  auto bad = slam.AddScan(scan, Pose2(nan, 0, 0));
  ASSERT_FALSE(bad);
  EXPECT_NE(bad.error().find("odometry"), std::string::npos) << bad.error();
  EXPECT_EQ(slam.num_scans(), 0);
  scan.ranges[0] = static_cast<float>(nan);
  scan.ranges[1] = -1.0f;
  scan.ranges[2] = std::numeric_limits<float>::infinity();
  auto ok = slam.AddScan(scan, Pose2());
  ASSERT_TRUE(ok) << ok.error();
  EXPECT_GE(ok->beams_rejected, 3);
  auto mixed = slam.AddScan(scan, std::nullopt);
  ASSERT_FALSE(mixed);
  EXPECT_NE(mixed.error().find("odometry"), std::string::npos);
  sensors::LaserScan geometry_nan = scan;
  geometry_nan.angle_increment_rad = nan;
  EXPECT_FALSE(slam.AddScan(geometry_nan, Pose2()));
  EXPECT_EQ(slam.num_scans(), 1);
}

// Regression test on real data: the first 150 scans of the Intel Research Lab log (keyframed,
// about 0.6 m and 15 deg apart), odometry as the prior, scored against the corrected poses.
// Measured: 1-scan RPE 0.029 m / 0.35 deg, 20-scan 0.107 m (raw odometry: 0.054 m / 2.9 deg;
// the first scans are matched against a young map, so this is worse than the whole log).
// Bounds: the measured values plus 25-50 % margin, and below odometry (8x in rotation).
TEST(SlamFrontEnd, IntelFirst150ScansBeatOdometry) {
  auto log = io::LoadCarmenLog(std::string(SONARFLEET_SHARED_DATA_DIR) + "/carmen-corrected/intel-corrected.log.gz");
  ASSERT_TRUE(log) << log.error();
  ASSERT_GE(log->scans.size(), 150u);
  SlamFrontEnd slam;
  std::vector<Pose2> est, ref, odo;
  for (size_t i = 0; i < 150; ++i) {
    const auto& c = log->scans[i];
    sensors::LaserScan s;
    s.angle_min_rad = c.angle_min_rad;
    s.angle_increment_rad = c.angle_increment_rad;
    s.range_max_m = c.max_range_m;
    s.ranges = c.ranges_m;
    s.mount = c.laser_offset;
    auto up = slam.AddScan(s, c.odometry);
    ASSERT_TRUE(up) << up.error();
    est.push_back(up->pose);
    ref.push_back(c.logged_pose);
    odo.push_back(c.odometry);
  }
  auto rpe = ComputeRelativePoseError(est, ref, 1);
  auto rpe20 = ComputeRelativePoseError(est, ref, 20);
  auto odo_rpe = ComputeRelativePoseError(odo, ref, 1);
  ASSERT_TRUE(rpe && rpe20 && odo_rpe);
  RecordProperty("rpe1_trans_m", std::to_string(rpe->mean_translation_m));
  RecordProperty("rpe1_rot_deg", std::to_string(rpe->mean_rotation_deg));
  std::printf("intel 150: slam %.4f m %.3f deg, odometry %.4f m %.3f deg, slam 20-scan %.4f m\n",
              rpe->mean_translation_m, rpe->mean_rotation_deg, odo_rpe->mean_translation_m,
              odo_rpe->mean_rotation_deg, rpe20->mean_translation_m);
  EXPECT_GT(odo_rpe->mean_translation_m, 0.04);
  EXPECT_GT(odo_rpe->mean_rotation_deg, 1.5);
  EXPECT_LT(rpe->mean_translation_m, 0.045);
  EXPECT_LT(rpe->mean_rotation_deg, 0.55);
  EXPECT_LT(rpe20->mean_translation_m, 0.15);
  EXPECT_LT(rpe->mean_translation_m, 0.85 * odo_rpe->mean_translation_m);
  EXPECT_LT(rpe->mean_rotation_deg, 0.25 * odo_rpe->mean_rotation_deg);
}

}  // namespace
}  // namespace sonarfleet::slam

namespace sonarfleet::slam {
namespace {

// The calibration run's failure (docs/calibration.md): the robot starts in a 6 x 5 m room
// 1.2 m from the back wall and drives forward along the long walls with a 4 m, 240 deg
// laser (the URG-04LX). The far wall is out of range, so the side walls are known only up
// to where the first scan saw them; each new scan sees them a little further and the
// gradient at the end of the known wall pulls those endpoints back onto it. With every
// endpoint matched and Hector's weak prior the front end stays behind (it lost 1.2 m in 6 s
// of the run); leaving out the endpoints that land on never-observed map, with the firmer
// prior that 10 Hz odometry deserves (rig::SlamReferenceOptions), it follows the motion.
double ForwardDriveError(bool rig_options) {
  const auto scene = testing::SceneWithWalls({testing::Wall(-1.2, -2.5, 4.8, -2.5), testing::Wall(4.8, -2.5, 4.8, 2.5),
                                              testing::Wall(4.8, 2.5, -1.2, 2.5), testing::Wall(-1.2, 2.5, -1.2, -2.5)});
  sensors::LaserModelOptions laser = testing::TestLaser(4.0);
  laser.angle_min_rad = -120 * kDeg;
  laser.angle_increment_rad = 0.36 * kDeg;
  laser.num_beams = 667;
  std::mt19937_64 rng(5);
  SlamFrontEndOptions o;
  if (rig_options) {
    o.matcher.observed_endpoints_only = true;
    o.matcher.prior_translation_weight = 2000;
  }
  SlamFrontEnd slam(o);
  double worst = 0;
  for (int k = 0; k <= 40; ++k) {  // 3 cm per scan (0.3 m/s at 10 Hz), 1.2 m in all
    const Pose2 truth(0.03 * k, 0, 0);
    auto up = slam.AddScan(testing::ScanAt(scene, truth, laser, rng), truth);  // exact odometry
    EXPECT_TRUE(up);
    if (!up) return 1e9;
    worst = std::max(worst, std::abs(up->pose.x - truth.x));
  }
  return worst;
}

TEST(SlamFrontEnd, FollowsAForwardDriveAlongWallsSeenToTheirRangeLimit) {
  const double error = ForwardDriveError(true);
  // The back corners (and later the far wall) fix x: a match error of about a cell at most.
  EXPECT_LT(error, 0.05);
  const double hector = ForwardDriveError(false);
  EXPECT_GT(hector, 0.3);  // the failure this reproduces: it is still there with the defaults
  std::printf("worst x error along the drive: %.3f m with the rig's options, %.3f m with the defaults\n", error,
              hector);
}

}  // namespace
}  // namespace sonarfleet::slam
