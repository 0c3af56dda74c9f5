#pragma once
// A time-stamped pose: one line of a trajectory file (core/io/trajectory_io.h), a pose of
// the laser SLAM trajectory, the reference of the calibrations, a true pose of the simulator.
#include <cstdint>

#include "core/geometry/pose2.h"

namespace sonarfleet::geometry {

struct StampedPose {
  int64_t utime = 0;  // microseconds
  Pose2 pose;         // base frame in the trajectory's fixed frame
};

}  // namespace sonarfleet::geometry
