#pragma once
// The reference trajectory the calibrations need, from the laser SLAM front end: one pose
// per laser scan, with the raw odometry (nominal kinematics) interpolated at the scan's
// time as the prior. This is what `calibration-rig slam --trajectory` writes, in memory.
#include <vector>

#include "core/calibration/encoder_track.h"
#include "core/slam/slam_front_end.h"
#include "core/sensors/measurements.h"

namespace sonarfleet::rig {

struct SlamReferenceStats {
  int scans = 0, degenerate = 0, poor = 0, failed = 0;
};

// `odometry` in time order; scans before the first odometry sample are skipped.
std::vector<calibration::TimedPose> SlamReference(const std::vector<sensors::LaserScan>& scans,
                                                  const std::vector<sensors::OdometryMeasurement>& odometry,
                                                  const slam::SlamFrontEndOptions& options,
                                                  SlamReferenceStats* stats);

}  // namespace sonarfleet::rig
