#pragma once
// CARMEN log lines for tests (format: core/io/carmen_log.h).
#include <string>
#include <vector>

#include "core/geometry/pose2.h"

namespace sonarfleet::testing_support {

// "FLASER n r1..rn x y theta x y theta t host t": the pose doubles as the line's odometry.
inline std::string CarmenFlaser(const std::vector<double>& ranges, const geometry::Pose2& p, double t) {
  std::string s = "FLASER " + std::to_string(ranges.size());
  for (double r : ranges) s += " " + std::to_string(r);
  for (double v : {p.x, p.y, p.theta, p.x, p.y, p.theta, t}) s += " " + std::to_string(v);
  return s + " host " + std::to_string(t) + "\n";
}

// "ODOM x y theta 0 0 0 t host t".
inline std::string CarmenOdom(const geometry::Pose2& p, double t) {
  std::string s = "ODOM";
  for (double v : {p.x, p.y, p.theta, 0.0, 0.0, 0.0, t}) s += " " + std::to_string(v);
  return s + " host " + std::to_string(t) + "\n";
}

}  // namespace sonarfleet::testing_support
