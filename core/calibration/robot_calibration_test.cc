#include "core/calibration/robot_calibration.h"

#include <gtest/gtest.h>

namespace sonarfleet::calibration {
namespace {

robot::RobotModel Model() {
  robot::RobotModel m;
  m.name = "reference";
  for (int i = 0; i < 3; ++i) m.sonar.mounts.push_back({i, geometry::Pose2(0.1, 0.0, i), 0});
  return m;
}

TEST(RobotCalibrationTest, EveryFailureHasItsReasonAndNothingFailedIsPersisted) {
  const RobotCalibrationResult r = CalibrateRobot(Model(), {}, CalibrationInput{}, {});
  EXPECT_FALSE(r.ok());
  EXPECT_FALSE(r.kinematics.has_value());
  EXPECT_FALSE(r.kinematics_error.empty());
  ASSERT_EQ(r.sonars.size(), 3u);
  for (const SonarResult& s : r.sonars) {
    EXPECT_FALSE(s.calibration.has_value());
    EXPECT_NE(s.error.find("sonar " + std::to_string(s.index)), std::string::npos) << s.error;
  }
  EXPECT_DOUBLE_EQ(r.sonars[2].guess.theta, 2.0);  // no guesses: the model's mounts
  const io::RobotCalibrationRecord rec = ToRecord(r, "ref", "reference", 5, "test");
  EXPECT_FALSE(rec.kinematics.has_value());
  EXPECT_TRUE(rec.sonars.empty());
  EXPECT_EQ(rec.robot_id, "ref");
  EXPECT_EQ(rec.calibrated_utime, 5);
}

TEST(RobotCalibrationTest, ToRecordCarriesEstimatesAndUncertainties) {
  RobotCalibrationResult r;
  KinematicCalibration k;
  k.params.wheel_radius_left_m = 0.041;
  k.params.wheel_radius_right_m = 0.039;
  k.params.baseline_m = 0.31;
  k.std_baseline_m = 1e-4;
  k.covariance(2, 2) = 1e-8;
  r.kinematics = k;
  SonarCalibration c;
  c.index = 1;
  c.pose = geometry::Pose2(0.1, 0.2, 0.3);
  c.std_theta_rad = 0.002;
  c.num_inliers = 77;
  r.sonars.push_back({1, geometry::Pose2(), c, ""});
  r.sonars.push_back({2, geometry::Pose2(), std::nullopt, "sonar 2: no wall seen"});
  const io::RobotCalibrationRecord rec = ToRecord(r, "ref", "reference", 1, "d");
  ASSERT_TRUE(rec.kinematics.has_value());
  EXPECT_DOUBLE_EQ(rec.kinematics->baseline_m, 0.31);
  EXPECT_DOUBLE_EQ(rec.kinematics->std_baseline_m, 1e-4);
  EXPECT_DOUBLE_EQ(rec.kinematics->covariance(2, 2), 1e-8);
  ASSERT_EQ(rec.sonars.size(), 1u);
  EXPECT_EQ(rec.sonars[0].index, 1);
  EXPECT_DOUBLE_EQ(rec.sonars[0].pose.y, 0.2);
  EXPECT_DOUBLE_EQ(rec.sonars[0].std_theta_rad, 0.002);
  EXPECT_EQ(rec.sonars[0].num_measurements, 77);
}

}  // namespace
}  // namespace sonarfleet::calibration
