#pragma once
// Laser scans (with odometry and, for corrected CARMEN logs, the reference pose) read for
// the offline SLAM front end, from a CARMEN log or from an LCM log of the simulator's
// reference robot.
#include <optional>
#include <string>
#include <vector>

#include "core/common/result.h"
#include "core/geometry/pose2.h"
#include "core/sensors/measurements.h"

namespace sonarfleet::rig {

struct SlamInputScan {
  double timestamp_s = 0;
  sensors::LaserScan scan;
  std::optional<geometry::Pose2> odometry;   // raw odometry at the scan
  std::optional<geometry::Pose2> reference;  // corrected pose (CARMEN corrected logs)
};

// FLASER/ROBOTLASER1 scans of a CARMEN log, with its leak-free raw odometry and the logged
// (corrected) pose as the reference. Fails with the parser's "<file>:<line>: ..." message.
Result<std::vector<SlamInputScan>> LoadCarmenScans(const std::string& path);

// LASER_<robot> laser_scan_t messages of an LCM log, each with the ODOM_<robot> pose
// interpolated at the scan's time (none before the first odometry message: such scans are
// dropped once odometry exists in the log). Undecodable/malformed messages are counted in
// *rejected and skipped.
Result<std::vector<SlamInputScan>> LoadLcmScans(const std::string& path, const std::string& robot_id,
                                                int* rejected);

}  // namespace sonarfleet::rig
