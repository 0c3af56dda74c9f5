// The calibration file: round trip, applying it to a robot model, and every kind of bad
// file giving an error that names the file and the key.
#include "core/io/calibration_io.h"

#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "core/common/testing/sample_calibration.h"
#include "core/common/testing/scratch_dir.h"
#include "core/io/robot_model_io.h"

namespace sonarfleet::io {
namespace {

RobotCalibrationRecord Sample() { return testing_support::SampleCalibration({0, 4}); }

TEST(CalibrationIoTest, RoundTrip) {
  testing_support::ScratchDir dir("calibration_io");
  const std::string path = dir.Path("ref.calibration.yaml");
  ASSERT_TRUE(SaveCalibration(path, Sample()).ok());
  const auto r = LoadCalibration(path);
  ASSERT_TRUE(r.ok()) << r.error();
  const RobotCalibrationRecord s = Sample();
  EXPECT_EQ(r->robot_id, "ref");
  EXPECT_EQ(r->model, "reference");
  EXPECT_EQ(r->calibrated_utime, s.calibrated_utime);
  EXPECT_EQ(r->description, s.description);
  ASSERT_TRUE(r->kinematics.has_value());
  EXPECT_NEAR(r->kinematics->wheel_radius_left_m, s.kinematics->wheel_radius_left_m, 1e-12);
  EXPECT_NEAR(r->kinematics->baseline_m, s.kinematics->baseline_m, 1e-11);
  EXPECT_NEAR(r->kinematics->std_baseline_m, 1.1e-4, 1e-9);
  EXPECT_NEAR(r->kinematics->covariance(2, 2), 1.21e-8, 1e-13);
  EXPECT_NEAR(r->kinematics->covariance(0, 1), 2e-11, 1e-16);
  ASSERT_EQ(r->sonars.size(), 2u);
  EXPECT_EQ(r->sonars[1].index, 4);
  EXPECT_NEAR(r->sonars[1].pose.x, s.sonars[1].pose.x, 1e-6);
  EXPECT_NEAR(r->sonars[1].pose.theta, s.sonars[1].pose.theta, 1e-6);
  EXPECT_NEAR(r->sonars[1].std_theta_rad, s.sonars[1].std_theta_rad, 1e-3 * s.sonars[1].std_theta_rad);  // 4 digits
  EXPECT_NEAR(r->sonars[1].std_x_m, s.sonars[1].std_x_m, 1e-6);
  EXPECT_EQ(r->sonars[0].num_measurements, s.sonars[0].num_measurements);
}

TEST(CalibrationIoTest, AppliesToTheModelItCalibrates) {
  auto model = LoadRobotModel(std::string(SONARFLEET_SOURCE_DIR) + "/config/robots/reference.yaml");
  ASSERT_TRUE(model.ok()) << model.error();
  const auto m = ApplyCalibration(*model, Sample());
  ASSERT_TRUE(m.ok()) << m.error();
  EXPECT_DOUBLE_EQ(m->kinematics.wheel_radius_left_m, 0.042012345);
  EXPECT_DOUBLE_EQ(m->kinematics.baseline_m, 0.31501234);
  EXPECT_EQ(m->kinematics.ticks_per_revolution, model->kinematics.ticks_per_revolution);
  EXPECT_DOUBLE_EQ(m->sonar.mounts[4].pose.y, Sample().sonars[1].pose.y);
  EXPECT_DOUBLE_EQ(m->sonar.mounts[1].pose.x, model->sonar.mounts[1].pose.x);  // not calibrated: nominal
  RobotCalibrationRecord other = Sample();
  other.model = "default";
  const auto wrong = ApplyCalibration(*model, other);
  ASSERT_FALSE(wrong.ok());
  EXPECT_NE(wrong.error().find("for model 'default'"), std::string::npos) << wrong.error();
  RobotCalibrationRecord extra = Sample();
  extra.sonars.push_back({12, geometry::Pose2(), 0, 0, 0, 0, 0});
  const auto bad = ApplyCalibration(*model, extra);
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.error().find("sonar 12"), std::string::npos) << bad.error();
}

TEST(CalibrationIoTest, BadFilesNameTheFileAndTheKey) {
  testing_support::ScratchDir dir("calibration_io_bad");
  struct Case {
    std::string text;
    std::string expect;
  };
  const std::string head = "format_version: 1\nrobot_id: ref\nmodel: reference\n";
  const std::string kin =
      "kinematics:\n  wheel_radius_left_m: 0.04\n  wheel_radius_right_m: 0.04\n  baseline_m: 0.3\n"
      "  std_wheel_radius_left_m: 1e-5\n  std_wheel_radius_right_m: 1e-5\n  std_baseline_m: 1e-4\n";
  const std::vector<Case> cases = {
      {head + "colour: blue\n", "colour"},
      {"format_version: 2\nrobot_id: ref\nmodel: reference\n", "unsupported version 2"},
      {"format_version: 1\nmodel: reference\n", "robot_id: missing required key"},
      {head + kin + "  wheel_sise_m: 3\n", "kinematics: unknown key 'wheel_sise_m'"},
      {head + kin + "  covariance: [1, 2]\n", "kinematics.covariance"},
      {head + "kinematics:\n  wheel_radius_left_m: .nan\n  wheel_radius_right_m: 0.04\n  baseline_m: 0.3\n"
              "  std_wheel_radius_left_m: 1e-5\n  std_wheel_radius_right_m: 1e-5\n  std_baseline_m: 1e-4\n",
       "kinematics.wheel_radius_left_m: must be a finite number"},
      {head + "sonars:\n  - {index: 0, x_m: 0.1, y_m: 0, theta_deg: 0, std_x_m: 0, std_y_m: 0, std_theta_deg: 0, z_m: 1}\n",
       "sonars[0]: unknown key 'z_m'"},
      {head + "sonars:\n  - {index: 0, x_m: 0.1, y_m: 0, theta_deg: 0, std_x_m: 0, std_y_m: 0, std_theta_deg: 0}\n"
              "  - {index: 0, x_m: 0.1, y_m: 0, theta_deg: 0, std_x_m: 0, std_y_m: 0, std_theta_deg: 0}\n",
       "duplicate sonar index 0"},
      {head + "sonars: 3\n", "sonars: expected a list"},
      {"format_version: [1\n", "ref.yaml"},
  };
  for (size_t i = 0; i < cases.size(); ++i) {
    const std::string path = dir.Write("ref.yaml", cases[i].text);
    const auto r = LoadCalibration(path);
    ASSERT_FALSE(r.ok()) << "case " << i;
    EXPECT_NE(r.error().find(path), std::string::npos) << "case " << i << ": " << r.error();
    EXPECT_NE(r.error().find(cases[i].expect), std::string::npos) << "case " << i << ": " << r.error();
  }
  EXPECT_FALSE(LoadCalibration(dir.Path("missing.yaml")).ok());
  EXPECT_FALSE(SaveCalibration(dir.Path("no/such/dir/x.yaml"), Sample()).ok());
}

}  // namespace
}  // namespace sonarfleet::io
