#pragma once
// Speed near other robots (traffic, the server's directive max_v_mps): a robot with another
// one close ahead of it drives slowly, so that its sonars and its avoidance, the last line
// against contact, get time to act. Sonar hears little of a round body seen off a cone's
// axis, and a robot following another at 0.35-0.4 m/s in the classroom fleet drove into it.
#include <Eigen/Core>
#include <vector>

#include "core/geometry/pose2.h"

namespace sonarfleet::fleet {

struct ProximitySpeedOptions {
  double max_v_mps = 0.25;  // the cap near another robot; <= 0: no cap ever (off)
  double near_m = 1.2;      // centre to centre
  // Only robots ahead count: within this of the robot's heading, either way (a robot
  // driving away from another one needs no cap).
  double ahead_half_angle_rad = 1.9;  // about 110 deg
};

// The speed cap for a robot at `pose` (map frame, estimated) among `others` (the other
// robots' estimated positions; one at the robot's own position, e.g. itself, is ignored):
// options.max_v_mps when one of them is near and ahead, else 0 (the directive's "no cap").
double ProximitySpeedCap(const geometry::Pose2& pose, const std::vector<Eigen::Vector2d>& others,
                         const ProximitySpeedOptions& options);

}  // namespace sonarfleet::fleet
