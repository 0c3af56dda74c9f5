#include "core/localization/laser_localizer.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "core/common/testing/test_grids.h"
#include "core/common/testing/test_robots.h"
#include "core/sensors/laser_model.h"
#include "core/sensors/range_scene.h"

namespace sonarfleet::localization {
namespace {

using geometry::Pose2;

robot::RobotModel Model() { return testing_support::EightSonarRing(); }

class LaserLocalizerTest : public ::testing::Test {
 protected:
  LaserLocalizerTest()
      : map_(testing_support::LRoom()),
        scene_(grid::DistanceField(map_, {true, 1e9}), {}),
        laser_(*sensors::LaserPreset("urg-04lx")),
        field_(std::make_shared<LaserLikelihoodField>(map_, laser_.range_max_m)) {}

  sensors::LaserScan Scan(const Pose2& truth, std::mt19937_64& rng, int64_t utime) const {
    sensors::LaserScan scan;
    scan.utime = utime;
    scan.angle_min_rad = laser_.angle_min_rad;
    scan.angle_increment_rad = laser_.angle_increment_rad;
    scan.range_min_m = laser_.range_min_m;
    scan.range_max_m = laser_.range_max_m;
    scan.mount = mount_;
    scan.ranges = sensors::SimulateLaserScan(scene_, truth * mount_, laser_, rng);
    return scan;
  }

  grid::OccupancyGrid map_;
  sensors::RangeScene scene_;
  sensors::LaserModelOptions laser_;
  Pose2 mount_{0.05, 0.0, 0.0};
  std::shared_ptr<LaserLikelihoodField> field_;
};

TEST_F(LaserLocalizerTest, FieldIsThrunsLikelihoodOfTheDistanceToTheNearestWall) {
  const LaserLikelihoodFieldOptions o;
  const double s = o.sigma_hit_m;
  auto log_p = [&](double d) {
    return std::log(o.z_hit * std::exp(-0.5 * d * d / (s * s)) / (s * std::sqrt(2 * M_PI)) + o.z_rand / 4.0);
  };
  // Inside a wall, the distance to free space: the inner wall cell (1, 50) is one cell from
  // the free cell (2, 50); the outer one (0, 50) two.
  EXPECT_NEAR(field_->LogLikelihoodAt(0.075f, 2.525f), log_p(0.05), 1e-5);
  EXPECT_NEAR(field_->LogLikelihoodAt(0.025f, 2.525f), log_p(0.10), 1e-5);
  // Cell (22, 22), centre (1.125, 1.125): the nearest wall cell centres are the outer walls'
  // inner ones at 0.075 m (the pillar starts at 2.0 m), so d = 1.05.
  EXPECT_NEAR(field_->LogLikelihoodAt(1.125f, 1.125f), log_p(1.05), 0.01);
  // Outside the map: as far as the clamp.
  EXPECT_FLOAT_EQ(field_->LogLikelihoodAt(-5.f, -5.f), static_cast<float>(log_p(o.max_distance_m)));
}

TEST_F(LaserLocalizerTest, TruePoseScoresBestAgainstNearbyPoses) {
  std::mt19937_64 rng(3);
  const Pose2 truth(3.0, 2.0, 0.4);
  const auto points = field_->EndPoints(Scan(truth, rng, 0));
  ASSERT_EQ(points.size(), 30u);
  auto ll = [&](const Pose2& p) {
    return field_->LogLikelihood(static_cast<float>(p.x), static_cast<float>(p.y), static_cast<float>(p.theta), points,
                                 nullptr);
  };
  const float at_truth = ll(truth);
  // A beam whose wall lies across a 0.2 m offset loses exponent * d^2 / (2 sigma^2) = 0.011
  // (0.1 rad at 2-4 m moves end points 0.2-0.4 m); a third of the 30 beams at least do.
  for (const Pose2& off : {Pose2(0.2, 0, 0), Pose2(0, 0.2, 0), Pose2(-0.2, 0, 0), Pose2(0, 0, 0.1), Pose2(0, 0, -0.1)})
    EXPECT_GT(at_truth, ll(truth * off) + 0.1) << off.x << " " << off.y << " " << off.theta;
}

// Global localization in the L room from a uniform prior, driving a loop with slipping
// odometry, through the sonar filter's machinery with the laser field.
TEST_F(LaserLocalizerTest, GlobalLocalizationFromAUniformPrior) {
  const robot::RobotModel model = Model();
  auto table = std::make_shared<SonarRangeTable>(map_, model.sonar.model);
  for (uint64_t seed : {1, 2}) {
    SonarLocalizerOptions options;
    options.mcl.initial_particles = 20000;
    LaserLocalizer localizer(table, field_, model, options, seed);
    std::mt19937_64 rng(seed);
    std::normal_distribution<double> slip(0.0, 0.01);
    Pose2 truth(1.2, 1.2, 0.0), odom;
    int64_t utime = 0;
    int updates = 0;
    for (int k = 0; k < 200; ++k) {
      const Pose2 step = k % 50 < 40 ? Pose2(0.05, 0, 0) : Pose2(0, 0, M_PI / 20);  // 2 m legs, 90 deg turns
      truth = truth * step;
      odom = odom * Pose2(step.x * (1 + slip(rng)), 0, step.theta * (1 + slip(rng)));
      utime += 100000;
      sensors::OdometryMeasurement m;
      m.utime = utime;
      m.pose = odom;
      localizer.OnOdometry(m);
      localizer.OnLaser(Scan(truth, rng, utime));
      updates += localizer.Update(utime);
    }
    // 5 cm steps with slip reach update_min_travel_m only about every other time; turns always.
    EXPECT_GT(updates, 100);
    const auto& e = localizer.estimate();
    EXPECT_EQ(e.state, MclState::kLocalized) << "seed " << seed;
    // A flat field (sigma_hit 0.3 m, exponent 0.05: 1.5 beams' weight per update) leaves a
    // cloud of about the "localized" size (0.2 m, 8 deg); the same bounds as SonarMcl's test.
    EXPECT_LT((e.pose.translation() - truth.translation()).norm(), 0.15) << "seed " << seed;
    EXPECT_LT(std::abs(geometry::NormalizeAngle(e.pose.theta - truth.theta)), 5.0 * M_PI / 180) << "seed " << seed;
  }
}

}  // namespace
}  // namespace sonarfleet::localization
