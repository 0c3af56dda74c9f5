#pragma once
// `calibration-rig calibrate`: wheel-kinematics and sonar extrinsic calibration offline,
// from an LCM log of the reference robot and its reference trajectory.
#include <string>
#include <vector>

#include "core/calibration/robot_calibration.h"
#include "core/common/counters.h"
#include "core/common/result.h"
#include "core/sensors/measurements.h"

namespace sonarfleet::rig {

// The reference robot's data in a log: LASER_, SONAR_, ODOM_ and (simulation)
// GROUND_TRUTH_<id>. Messages that do not decode or are malformed are counted and
// skipped.
struct CalibrationLog {
  calibration::CalibrationInput input;  // reference left empty: it comes from the trajectory file
  std::vector<sensors::GroundTruth> ground_truth;
  int ticks_per_revolution = 0;  // as the odometry messages say (0: none)
  int64_t events = 0;
  Counters rejected;
};

// Fails when the log cannot be opened.
Result<CalibrationLog> ReadCalibrationLog(const std::string& path, const std::string& robot_id);

// calibration-rig calibrate --log IN.lcmlog --trajectory FILE [--robot ID] [--model NAME|PATH]
//   [--out CALIB.yaml] [--report FILE.json] [--world NAME|PATH]
// Returns 0 when everything was calibrated, 1 when something failed (the reason is
// printed and in the report), 2 on bad usage.
int RunCalibrate(int argc, char** argv);

}  // namespace sonarfleet::rig
