#pragma once
// Writes a simulated calibration run (sim/engine/calibration_run.h) as the LCM log
// lcm-logger would have recorded, so `calibration-rig calibrate` can be tried on it.
#include <string>

#include "core/common/result.h"
#include "sim/engine/calibration_run.h"

namespace sonarfleet::rig {

// LASER_, SONAR_, ODOM_ and GROUND_TRUTH_<id>, in time order.
Status WriteCalibrationLog(const std::string& path, const sim::CalibrationSim& run);

}  // namespace sonarfleet::rig
