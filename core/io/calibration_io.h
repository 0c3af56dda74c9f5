#pragma once
// A robot's calibration as a YAML file (format version 1): wheel radii and baseline, and
// every sonar's pose on the base, each with its standard deviation. Read strictly: an
// unknown key, a missing one or a non-finite number is an error naming the file and key.
//
//   format_version: 1
//   robot_id: ref
//   model: reference                 # config/robots/<model>.yaml it calibrates
//   calibrated_utime: 0              # us; identifies the calibration run
//   description: "..."
//   kinematics:                      # optional (absent: not calibrated)
//     wheel_radius_left_m: 0.042
//     wheel_radius_right_m: 0.038
//     baseline_m: 0.315
//     std_wheel_radius_left_m: 1e-5
//     std_wheel_radius_right_m: 1e-5
//     std_baseline_m: 1e-4
//     covariance: [9 numbers]        # m^2, row-major (r_left, r_right, baseline)
//     residual_rms_m: 0.014
//   sonars:                          # the sonars calibrated (others keep the model's mount)
//     - {index: 0, x_m: 0.15, y_m: 0.0, theta_deg: 0.0, std_x_m: 0.001, std_y_m: 0.001,
//        std_theta_deg: 0.1, num_measurements: 4000, rms_error_m: 0.02}
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "core/common/result.h"
#include "core/geometry/pose2.h"
#include "core/robot/robot_model.h"

namespace sonarfleet::io {

inline constexpr int kCalibrationFormatVersion = 1;

struct KinematicsCalibrationRecord {
  double wheel_radius_left_m = 0.0;
  double wheel_radius_right_m = 0.0;
  double baseline_m = 0.0;
  double std_wheel_radius_left_m = 0.0;
  double std_wheel_radius_right_m = 0.0;
  double std_baseline_m = 0.0;
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();
  double residual_rms_m = 0.0;
};

struct SonarCalibrationRecord {
  int index = 0;
  geometry::Pose2 pose;  // base frame
  double std_x_m = 0.0;
  double std_y_m = 0.0;
  double std_theta_rad = 0.0;
  int num_measurements = 0;
  double rms_error_m = 0.0;
};

struct RobotCalibrationRecord {
  std::string robot_id;
  std::string model;
  int64_t calibrated_utime = 0;
  std::string description;
  std::optional<KinematicsCalibrationRecord> kinematics;
  std::vector<SonarCalibrationRecord> sonars;
};

// Writes the file; fails naming the path when it cannot.
Status SaveCalibration(const std::string& path, const RobotCalibrationRecord& calibration);
// Reads a file; every problem is reported as "<file>: <key>: <problem>".
Result<RobotCalibrationRecord> LoadCalibration(const std::string& path);

// The model with the calibrated kinematics and sonar mounts in place of the nominal
// ones. Fails when the calibration is for another model or names a sonar the model
// does not have.
Result<robot::RobotModel> ApplyCalibration(const robot::RobotModel& model, const RobotCalibrationRecord& calibration);

}  // namespace sonarfleet::io
