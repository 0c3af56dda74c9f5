#pragma once
// An analytic URG-04LX-like laser scan (240 deg, 0.36 deg) inside an axis-aligned
// rectangular room, for tests of laser line algorithms.
#include <cmath>
#include <random>

#include <Eigen/Core>

#include "core/sensors/measurements.h"

namespace sonarfleet::testing_support {

// From `laser` (map frame) inside [lo, hi], with white range noise; beams that would
// read beyond range_max_m read range_max_m + 1 (no return).
inline sensors::LaserScan RoomScan(const geometry::Pose2& laser, const Eigen::Vector2d& lo, const Eigen::Vector2d& hi,
                                   double noise_m = 0.0, uint64_t seed = 1, double range_max_m = 4.0) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> n(0.0, noise_m);
  sensors::LaserScan s;
  s.angle_min_rad = -120.0 * M_PI / 180.0;
  s.angle_increment_rad = 0.36 * M_PI / 180.0;
  s.range_min_m = 0.02;
  s.range_max_m = range_max_m;
  for (int i = 0; i < 667; ++i) {
    const double a = laser.theta + s.angle_min_rad + i * s.angle_increment_rad;
    const double c = std::cos(a), sn = std::sin(a);
    double r = 1e9;
    if (c > 1e-9) r = std::min(r, (hi.x() - laser.x) / c);
    if (c < -1e-9) r = std::min(r, (lo.x() - laser.x) / c);
    if (sn > 1e-9) r = std::min(r, (hi.y() - laser.y) / sn);
    if (sn < -1e-9) r = std::min(r, (lo.y() - laser.y) / sn);
    if (noise_m > 0.0) r += n(rng);
    s.ranges.push_back(r < s.range_max_m ? float(r) : float(s.range_max_m + 1.0));
  }
  return s;
}

}  // namespace sonarfleet::testing_support
