#pragma once
// Sensor data as the core algorithms see it (the bridge converts to/from LCM).
// Times are microseconds (utime), the same clock as the messages.
#include <cstdint>
#include <vector>

#include "core/geometry/pose2.h"
#include "core/sensors/sonar_model.h"

namespace sonarfleet::sensors {

struct OdometryMeasurement {
  int64_t utime = 0;
  int64_t left_ticks = 0;   // cumulative encoder counts
  int64_t right_ticks = 0;
  int ticks_per_revolution = 0;
  geometry::Pose2 pose;     // dead-reckoned, odom frame, nominal kinematics
  double v_mps = 0.0;
  double omega_radps = 0.0;
};

struct SonarMeasurement {
  int index = 0;  // sonar index on the robot (config/robots mounts)
  double range_m = 0.0;
  SonarStatus status = SonarStatus::kNoEcho;
  int64_t fired_utime = 0;
};

struct SonarScan {
  int64_t utime = 0;
  std::vector<SonarMeasurement> readings;
  double min_range_m = 0.0;
  double max_range_m = 0.0;
  double half_angle_rad = 0.0;
};

struct LaserScan {
  int64_t utime = 0;
  double angle_min_rad = 0.0;
  double angle_increment_rad = 0.0;
  double range_min_m = 0.0;
  double range_max_m = 0.0;
  std::vector<float> ranges;  // > range_max_m: no return
  geometry::Pose2 mount;      // laser in the base frame
};

struct GroundTruth {
  int64_t utime = 0;
  geometry::Pose2 pose;  // map frame
  double v_mps = 0.0;
  double omega_radps = 0.0;
  bool in_collision = false;
};

}  // namespace sonarfleet::sensors
