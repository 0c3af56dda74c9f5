#pragma once
// The reference robot's calibration run in simulation, in process (no LCM): the robot
// drives the calibration manoeuvre (feedback on its true pose, standing in for the SLAM
// pose) and everything the rig would record is collected; no LCM. The reference
// trajectory is the ground truth sampled at the laser scan times plus white
// scan-matching noise: what `calibration-rig slam --trajectory` will provide.
#include <cstdint>
#include <string>
#include <vector>

#include "core/calibration/robot_calibration.h"
#include "core/common/result.h"
#include "core/sensors/measurements.h"
#include "sim/engine/world.h"

namespace sonarfleet::sim {

struct CalibrationSimOptions {
  std::string world = "calibration-eval";  // maps/<world>.world.yaml or a path
  std::string robot_id = "ref";            // must carry a laser
  uint64_t seed = 1;
  double reference_noise_m = 0.01;          // white noise on the reference poses
  double reference_noise_rad = 0.3 * M_PI / 180.0;
  double max_duration_s = 900.0;
  double wall_margin_m = 0.8;               // manoeuvre keeps this far from the room's walls
  bool progress = false;                    // progress line on stderr
};

struct CalibrationSim {
  WorldRobot robot;  // nominal and true models
  calibration::CalibrationInput input;
  std::vector<sensors::OdometryMeasurement> odometry;
  std::vector<sensors::GroundTruth> ground_truth;
  bool manoeuvre_done = false;
  double sim_s = 0.0;
  int collisions = 0;
};

// Fails when the world cannot be loaded or has no such robot with a laser.
Result<CalibrationSim> RunCalibrationSim(const CalibrationSimOptions& options);

}  // namespace sonarfleet::sim
