#pragma once
// What fleet-agent accepts as its robot's calibration (issue 5 item 1, issue 3 item 6): the
// record served on CALIBRATION_<id> or read from --calibration FILE is checked against the
// robot's NOMINAL model before anything of it is used, and the calibrated model is always
// built from the nominal one, so the same calibration applied twice gives the same model.
#include <string>

#include "core/io/calibration_io.h"
#include "core/kinematics/diff_drive.h"
#include "core/robot/robot_model.h"

namespace sonarfleet::agents {

struct CalibrationLimits {
  // Wheel radii and baseline within this fraction of the nominal ones (the rig's simulated
  // robots are 5 % off; 20 % is a wrong robot or a wrong unit, not a worn tyre).
  double max_kinematics_fraction = 0.2;
  // A calibrated sonar mount within this of its nominal mount (seed 000 starts 30 cm /
  // 15 deg off; a sonar moved further than this has been re-fitted, not calibrated).
  double max_mount_offset_m = 0.10;
  double max_mount_angle_rad = 30.0 * M_PI / 180.0;
};

struct CalibrationCheck {
  bool ok = false;
  std::string reason;  // counter suffix when refused: "wrong_robot", "wrong_model", "not_finite", "out_of_range", "unknown_sonar"
  std::string detail;  // human-readable, names the field
  robot::RobotModel model;  // the calibrated model when ok
};

// Checks `calibration` for robot `robot_id` of model `nominal` and returns the calibrated
// model (nominal kinematics and mounts replaced by the calibrated ones), or why it is refused.
CalibrationCheck CheckCalibration(const robot::RobotModel& nominal, const std::string& robot_id,
                                  const io::RobotCalibrationRecord& calibration, const CalibrationLimits& limits = {});

// The driver turns a twist into wheel speeds with the NOMINAL kinematics (the firmware's
// ToWheelSpeeds): the twist to send it so that its wheels turn as `calibrated` needs for `twist`.
kinematics::Twist TwistForNominalDriver(const kinematics::DiffDriveParams& nominal,
                                        const kinematics::DiffDriveParams& calibrated, const kinematics::Twist& twist);

// The inverse: the twist the robot really makes when the nominal driver executes `reported`
// (a driver's reported v / omega are in nominal terms).
kinematics::Twist TwistFromNominalDriver(const kinematics::DiffDriveParams& nominal,
                                         const kinematics::DiffDriveParams& calibrated, const kinematics::Twist& reported);

// True when the two models have the same kinematics and sonar mounts (what a calibration changes).
bool SameCalibratedParameters(const robot::RobotModel& a, const robot::RobotModel& b);

}  // namespace sonarfleet::agents
