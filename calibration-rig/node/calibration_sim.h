#pragma once
// Writes a simulated drive of the reference robot (the calibration run,
// sim/engine/calibration_run.h, or a covering drive) as the LCM log lcm-logger would have
// recorded on the rig, so the rig's commands can be tried on it.
#include <string>
#include <vector>

#include "core/common/result.h"
#include "sim/engine/calibration_run.h"

namespace sonarfleet::rig {

// What the rig records of one drive; the pointers must outlive the call.
struct RigRecording {
  const std::vector<sensors::OdometryMeasurement>* odometry;
  const std::vector<sensors::SonarScan>* sonar;
  const std::vector<sensors::LaserScan>* laser;
  const std::vector<sensors::GroundTruth>* ground_truth;
};

// LASER_, SONAR_, ODOM_ and GROUND_TRUTH_<id>, in time order.
Status WriteRigLog(const std::string& path, const std::string& robot_id, const RigRecording& recording);

// The calibration run as WriteRigLog records it.
Status WriteCalibrationLog(const std::string& path, const sim::CalibrationSim& run);

}  // namespace sonarfleet::rig
