#pragma once
// A plausible calibration record of the reference robot for file and message tests.
#include <cmath>

#include "core/io/calibration_io.h"

namespace sonarfleet::testing_support {

// Kinematics 5 % off the reference model's and the sonars `sonars` (of the 8-ring).
inline io::RobotCalibrationRecord SampleCalibration(std::vector<int> sonars = {0, 4}) {
  io::RobotCalibrationRecord c;
  c.robot_id = "ref";
  c.model = "reference";
  c.calibrated_utime = 1700000000000123;
  c.description = "calib-eval seed 1: \"quoted\" text";
  io::KinematicsCalibrationRecord k;
  k.wheel_radius_left_m = 0.042012345;
  k.wheel_radius_right_m = 0.037987654;
  k.baseline_m = 0.31501234;
  k.std_wheel_radius_left_m = 1.2e-5;
  k.std_wheel_radius_right_m = 1.3e-5;
  k.std_baseline_m = 1.1e-4;
  k.covariance << 1.44e-10, 2e-11, 3e-11, 2e-11, 1.69e-10, 4e-11, 3e-11, 4e-11, 1.21e-8;
  k.residual_rms_m = 0.0141;
  c.kinematics = k;
  for (int i : sonars) {
    const double a = i * M_PI / 4;
    c.sonars.push_back({i, geometry::Pose2(0.15 * std::cos(a) + 0.001 * i, 0.15 * std::sin(a) - 0.002,
                                           geometry::NormalizeAngle(a + 0.01 * i)),
                        1e-3 * (i + 1), 2e-3, 0.002, 3000 + i, 0.02});
  }
  return c;
}

}  // namespace sonarfleet::testing_support
