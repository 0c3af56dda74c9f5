#include "core/calibration/sonar_extrinsic_calibration.h"
#include "core/calibration/sonar_observations.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "core/common/testing/test_grids.h"
#include "core/grid/distance_field.h"
#include "core/sensors/laser_model.h"
#include "core/sensors/sonar_model.h"

namespace sonarfleet::calibration {
namespace {

constexpr double kDeg = M_PI / 180.0;

// The reference robot's ring: 8 sonars 0.15 m from the centre every 45 deg, and the
// laser 5 cm ahead of the centre.
geometry::Pose2 NominalMount(int i) {
  const double a = i * 45.0 * kDeg;
  return {0.15 * std::cos(a), 0.15 * std::sin(a), a};
}
const geometry::Pose2 kLaserMount(0.05, 0.0, 0.0);

struct Rig {
  sensors::RangeScene scene;
  std::vector<geometry::Pose2> truth;  // true mounts
};

// A 6 x 5 m room (walls 2 cells thick at 5 cm, as maps/calibration) and mounts that are
// off the nominal ones by a few cm and degrees.
Rig MakeRig() {
  Rig rig{sensors::RangeScene(grid::DistanceField(testing_support::WalledRoom(120, 100)), {}), {}};
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int i = 0; i < 8; ++i) rig.truth.push_back(NominalMount(i) * geometry::Pose2(0.02 * u(rng), 0.02 * u(rng), 4 * kDeg * u(rng)));
  return rig;
}

// The robot turns in place at `stations`, a laser scan and a full ring reading every
// `step_deg`; the observations are built exactly as the rig builds them (lines of the
// scan plus the fused wall map for what the laser does not see behind it).
std::vector<SonarObservation> Observe(const Rig& rig, const std::vector<Eigen::Vector2d>& stations, double turn_deg,
                                      double step_deg, uint64_t seed, bool wall_map = true) {
  std::mt19937_64 rng(seed);
  const sensors::LaserModelOptions laser = *sensors::LaserPreset("urg-04lx");
  const sensors::SonarModelOptions sonar;
  std::vector<sensors::LaserScan> scans;
  std::vector<sensors::SonarScan> rings;
  std::vector<geometry::StampedPose> poses;
  int64_t utime = 0;
  for (const Eigen::Vector2d& st : stations) {
    for (double a = 0.0; a < turn_deg; a += step_deg) {
      const geometry::Pose2 base(st.x(), st.y(), a * kDeg);
      sensors::LaserScan scan;
      scan.utime = utime;
      scan.angle_min_rad = laser.angle_min_rad;
      scan.angle_increment_rad = laser.angle_increment_rad;
      scan.range_min_m = laser.range_min_m;
      scan.range_max_m = laser.range_max_m;
      scan.mount = kLaserMount;
      scan.ranges = sensors::SimulateLaserScan(rig.scene, base * kLaserMount, laser, rng);
      scans.push_back(scan);
      sensors::SonarScan ring;
      ring.utime = utime;
      for (int i = 0; i < 8; ++i) {
        const sensors::SonarEcho e = sensors::SimulateSonarEcho(rig.scene, base * rig.truth[i], sonar, rng);
        ring.readings.push_back({i, e.range_m, e.status, utime});
      }
      rings.push_back(ring);
      poses.push_back({utime, base});
      utime += 100000;
    }
  }
  SonarObservationOptions o;
  o.use_wall_map = wall_map;
  auto ds = BuildSonarObservations(scans, rings, poses, poses, o);
  return ds.observations;
}

TEST(PredictEchoTest, PerpendicularInsideTheConeAlongTheEdgeBeyond) {
  Line2 wall;
  wall.normal = {1, 0};
  wall.offset_m = 2.0;
  wall.a = {2, -5};
  wall.b = {2, 5};
  const SonarCalibrationOptions o;
  const auto head_on = PredictEcho({0.5, 0.0, 10 * kDeg}, wall, o);
  ASSERT_TRUE(head_on.has_value());
  EXPECT_NEAR(head_on->range_m, 1.5, 1e-12);  // the distance, whatever the axis inside the cone
  EXPECT_FALSE(head_on->edge);
  const auto edge = PredictEcho({0.5, 0.0, 25 * kDeg}, wall, o);
  ASSERT_TRUE(edge.has_value());
  EXPECT_TRUE(edge->edge);
  EXPECT_NEAR(edge->ray_offset_rad, -15 * kDeg, 1e-12);
  EXPECT_NEAR(edge->range_m, 1.5 / std::cos(10 * kDeg), 1e-12);
  EXPECT_FALSE(PredictEcho({0.5, 0.0, 50 * kDeg}, wall, o).has_value());   // beyond the critical angle
  EXPECT_FALSE(PredictEcho({2.5, 0.0, 180 * kDeg}, wall, o).has_value());  // behind the wall
}

TEST(SonarExtrinsicCalibrationTest, EverySonarFromGuessesThirtyCmAndFifteenDegOff) {
  const Rig rig = MakeRig();
  const auto obs = Observe(rig, {{1.5, 1.5}, {3.0, 2.5}, {4.5, 3.2}, {2.0, 3.5}}, 360.0, 1.5, 5);
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> dir(-M_PI, M_PI);
  for (int i = 0; i < 8; ++i) {
    const double a = dir(rng);
    const geometry::Pose2 t = rig.truth[i];
    const geometry::Pose2 guess(t.x + 0.3 * std::cos(a), t.y + 0.3 * std::sin(a), t.theta + (i % 2 ? 15 : -15) * kDeg);
    const auto r = CalibrateSonar(i, obs, guess, {});
    ASSERT_TRUE(r.ok()) << r.error();
    const double pos_err = (r->pose.translation() - t.translation()).norm();
    const double ang_err = std::abs(geometry::NormalizeAngle(r->pose.theta - t.theta));
    // Seed 000's figures (< 1 cm, < 0.5 deg), and consistent with its own covariance.
    EXPECT_LT(pos_err, 0.01) << "sonar " << i;
    EXPECT_LT(ang_err, 0.5 * kDeg) << "sonar " << i;
    EXPECT_LT(std::abs(r->pose.x - t.x), 4 * r->std_x_m + 0.002) << "sonar " << i;
    EXPECT_LT(std::abs(r->pose.y - t.y), 4 * r->std_y_m + 0.002) << "sonar " << i;
    EXPECT_LT(ang_err, 4 * r->std_theta_rad + 0.05 * kDeg) << "sonar " << i;
    EXPECT_GT(r->num_edge, 20) << "sonar " << i;
    // Range noise is 3 mm + 0.4 % (up to 1.9 cm at 4 m) plus a few mm of wall texture.
    EXPECT_LT(r->rms_error_m, 0.03) << "sonar " << i;
  }
}

TEST(SonarExtrinsicCalibrationTest, RefusesASonarThatSawNoWall) {
  const Rig rig = MakeRig();
  auto obs = Observe(rig, {{3.0, 2.5}}, 360.0, 4.0, 5);
  for (auto& o : obs) o.lines.clear();  // the laser saw nothing
  const auto r = CalibrateSonar(0, obs, NominalMount(0), {});
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().find("no wall seen"), std::string::npos) << r.error();
  EXPECT_FALSE(CalibrateSonar(9, obs, NominalMount(0), {}).ok());  // no such sonar
}

TEST(SonarExtrinsicCalibrationTest, RefusesWhenOneWallDirectionLeavesThePoseUnconstrained) {
  const Rig rig = MakeRig();
  // Standing still in front of the wall x = 6 with sonar 0 looking at it: every reading
  // has the same wall normal, so neither the position along the wall nor the axis is fixed.
  const auto obs = Observe(rig, {{4.5, 2.5}}, 1.0, 0.01, 5);
  const auto r = CalibrateSonar(0, obs, NominalMount(0), {});
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().find("not constrained"), std::string::npos) << r.error();
}

}  // namespace
}  // namespace sonarfleet::calibration
