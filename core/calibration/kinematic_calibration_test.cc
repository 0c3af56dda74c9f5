#include "core/calibration/kinematic_calibration.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace sonarfleet::calibration {
namespace {

kinematics::DiffDriveParams Nominal() {
  kinematics::DiffDriveParams p;
  p.wheel_radius_left_m = 0.04;
  p.wheel_radius_right_m = 0.04;
  p.baseline_m = 0.30;
  p.ticks_per_revolution = 1200;
  return p;
}

struct Data {
  std::vector<geometry::StampedPose> reference;
  std::vector<EncoderSample> encoders;
};

// Drives the TRUE robot through (v, omega, seconds) legs at 100 Hz: encoders at 50 Hz
// (quantized), reference poses at 10 Hz with white noise of the given size.
Data Drive(const kinematics::DiffDriveParams& truth, const std::vector<Eigen::Vector3d>& legs, double noise_m,
           double noise_rad, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> n01(0.0, 1.0);
  Data d;
  geometry::Pose2 pose;
  double phi_l = 0.0, phi_r = 0.0;
  int64_t utime = 0;
  const double dt = 0.01;
  int step = 0;
  auto sample = [&]() {
    if (step % 2 == 0) {
      const double k = truth.ticks_per_revolution / (2.0 * M_PI);
      d.encoders.push_back({utime, int64_t(std::floor(phi_l * k)), int64_t(std::floor(phi_r * k))});
    }
    if (step % 10 == 0) {
      d.reference.push_back({utime, geometry::Pose2(pose.x + noise_m * n01(rng), pose.y + noise_m * n01(rng),
                                                    pose.theta + noise_rad * n01(rng))});
    }
  };
  sample();
  for (const Eigen::Vector3d& leg : legs) {
    const kinematics::WheelSpeeds w = kinematics::ToWheelSpeeds(truth, {leg[0], leg[1]});
    for (int i = 0; i < int(std::lround(leg[2] / dt)); ++i) {
      phi_l += w.left_radps * dt;
      phi_r += w.right_radps * dt;
      pose = kinematics::IntegrateWheels(pose, truth, w.left_radps * dt, w.right_radps * dt);
      utime += 10000;
      ++step;
      sample();
    }
  }
  return d;
}

std::vector<Eigen::Vector3d> Manoeuvre() {
  std::vector<Eigen::Vector3d> legs;
  for (int i = 0; i < 6; ++i) {
    legs.push_back({0.3, 0.0, 6.0});    // straight
    legs.push_back({0.0, 1.0, 3.14});   // half turn in place
    legs.push_back({0.2, 0.4, 4.0});    // arc
    legs.push_back({0.0, -1.0, 2.0});
    legs.push_back({0.0, 0.0, 1.0});    // stop
    if (i == 2) legs.push_back({0.0, 0.0, 25.0});  // a long stop: rejected segments
  }
  return legs;
}

TEST(KinematicCalibrationTest, RecoversParametersFivePercentOffWithinTheirUncertainty) {
  kinematics::DiffDriveParams truth = Nominal();
  truth.wheel_radius_left_m *= 1.05;
  truth.wheel_radius_right_m *= 0.95;
  truth.baseline_m *= 1.05;
  const Data d = Drive(truth, Manoeuvre(), 0.01, 0.3 * M_PI / 180.0, 7);
  const auto r = CalibrateKinematics(d.reference, d.encoders, Nominal(), {});
  ASSERT_TRUE(r.ok()) << r.error();
  // The estimate must lie within 4 of its own standard deviations, and those must be
  // small enough to matter (0.3 % of the value).
  EXPECT_NEAR(r->params.wheel_radius_left_m, truth.wheel_radius_left_m, 4 * r->std_wheel_radius_left_m);
  EXPECT_NEAR(r->params.wheel_radius_right_m, truth.wheel_radius_right_m, 4 * r->std_wheel_radius_right_m);
  EXPECT_NEAR(r->params.baseline_m, truth.baseline_m, 4 * r->std_baseline_m);
  EXPECT_LT(r->std_wheel_radius_left_m, 0.001 * truth.wheel_radius_left_m);
  EXPECT_LT(r->std_baseline_m, 0.001 * truth.baseline_m);
  EXPECT_NEAR(r->params.wheel_radius_left_m, truth.wheel_radius_left_m, 0.003 * truth.wheel_radius_left_m);
  EXPECT_NEAR(r->params.wheel_radius_right_m, truth.wheel_radius_right_m, 0.003 * truth.wheel_radius_right_m);
  EXPECT_NEAR(r->params.baseline_m, truth.baseline_m, 0.003 * truth.baseline_m);
  // Stops are rejected as segments without motion; the position residual per sample is
  // the reference noise, 1 cm per axis: sqrt(2) cm.
  EXPECT_GT(r->num_rejected_still, 0);
  EXPECT_NEAR(r->residual_rms_m, 0.0141, 0.002);
  EXPECT_NEAR(r->residual_rms_rad, 0.3 * M_PI / 180.0, 0.001);
}

// What the laser SLAM front end once did on the calibration run (docs/calibration.md): the
// reference stands still for 6 s while the robot drives, then goes on shifted by what it
// missed. The segments spanning it must be rejected as outliers, not taken for the truth.
TEST(KinematicCalibrationTest, ASegmentWhereTheReferenceStuckIsRejected) {
  kinematics::DiffDriveParams truth = Nominal();
  truth.wheel_radius_left_m *= 1.05;
  truth.wheel_radius_right_m *= 0.95;
  truth.baseline_m *= 1.05;
  Data d = Drive(truth, Manoeuvre(), 0.01, 0.3 * M_PI / 180.0, 7);
  const int64_t t0 = d.reference.front().utime + 2000000, t1 = t0 + 6000000;  // the first straight
  const auto at = [&](int64_t t) {
    for (const auto& p : d.reference)
      if (p.utime >= t) return p.pose;
    return d.reference.back().pose;
  };
  const geometry::Pose2 stuck = at(t0);
  const Eigen::Vector2d missed = at(t1).translation() - stuck.translation();
  ASSERT_GT(missed.norm(), 1.0);
  for (auto& p : d.reference) {
    if (p.utime >= t0 && p.utime < t1) p.pose = geometry::Pose2(stuck.x, stuck.y, p.pose.theta);
    if (p.utime >= t1) p.pose = geometry::Pose2(p.pose.x - missed.x(), p.pose.y - missed.y(), p.pose.theta);
  }
  const auto r = CalibrateKinematics(d.reference, d.encoders, Nominal(), {});
  ASSERT_TRUE(r.ok()) << r.error();
  EXPECT_GE(r->num_rejected_outlier, 1);
  EXPECT_NEAR(r->params.wheel_radius_left_m, truth.wheel_radius_left_m, 0.003 * truth.wheel_radius_left_m);
  EXPECT_NEAR(r->params.wheel_radius_right_m, truth.wheel_radius_right_m, 0.003 * truth.wheel_radius_right_m);
  EXPECT_NEAR(r->params.baseline_m, truth.baseline_m, 0.003 * truth.baseline_m);
}

TEST(KinematicCalibrationTest, NoiseFreeReferenceGivesTheTruthExactly) {
  kinematics::DiffDriveParams truth = Nominal();
  truth.wheel_radius_left_m *= 1.02;
  truth.baseline_m *= 0.97;
  const Data d = Drive(truth, Manoeuvre(), 0.0, 0.0, 1);
  const auto r = CalibrateKinematics(d.reference, d.encoders, Nominal(), {});
  ASSERT_TRUE(r.ok()) << r.error();
  // Only tick quantization remains (1/1200 rev per sample).
  EXPECT_NEAR(r->params.wheel_radius_left_m, truth.wheel_radius_left_m, 2e-5);
  EXPECT_NEAR(r->params.wheel_radius_right_m, truth.wheel_radius_right_m, 2e-5);
  EXPECT_NEAR(r->params.baseline_m, truth.baseline_m, 2e-4);
}

TEST(KinematicCalibrationTest, RefusesDataWithoutTurning) {
  std::vector<Eigen::Vector3d> legs;
  for (int i = 0; i < 10; ++i) legs.push_back({0.3, 0.0, 4.0}), legs.push_back({-0.3, 0.0, 4.0});
  const Data d = Drive(Nominal(), legs, 0.01, 0.005, 3);
  const auto r = CalibrateKinematics(d.reference, d.encoders, Nominal(), {});
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().find("no turning"), std::string::npos) << r.error();
}

TEST(KinematicCalibrationTest, RefusesDataWithoutDriving) {
  std::vector<Eigen::Vector3d> legs = {{0.0, 1.0, 30.0}, {0.0, -1.0, 30.0}};
  const Data d = Drive(Nominal(), legs, 0.01, 0.005, 3);
  const auto r = CalibrateKinematics(d.reference, d.encoders, Nominal(), {});
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().find("too little driving"), std::string::npos) << r.error();
}

TEST(KinematicCalibrationTest, RefusesAStandingRobot) {
  const Data d = Drive(Nominal(), {{0.0, 0.0, 60.0}}, 0.01, 0.005, 3);
  const auto r = CalibrateKinematics(d.reference, d.encoders, Nominal(), {});
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().find("segments with motion"), std::string::npos) << r.error();
}

TEST(EncoderTrackTest, IntegratesAndInterpolates) {
  const Data d = Drive(Nominal(), {{0.2, 0.5, 2.0}}, 0.0, 0.0, 1);
  const auto track = IntegrateEncoders(d.encoders, Nominal());
  ASSERT_EQ(track.size(), d.encoders.size());
  EXPECT_NEAR(track.back().pose.theta, 1.0, 0.01);
  const auto mid = InterpolatePose(track, 1010000, 50000);
  ASSERT_TRUE(mid.has_value());
  EXPECT_NEAR(mid->theta, 0.505, 0.01);
  EXPECT_FALSE(InterpolatePose(track, -1, 50000).has_value());
  EXPECT_FALSE(InterpolatePose(track, 1010000, 1000).has_value());  // gap larger than allowed
  const auto ticks = InterpolateTicks(d.encoders, 10000, 50000);
  ASSERT_TRUE(ticks.has_value());
  EXPECT_NEAR((*ticks)[0], 0.5 * (d.encoders[0].left_ticks + d.encoders[1].left_ticks), 1e-9);
}

}  // namespace
}  // namespace sonarfleet::calibration
