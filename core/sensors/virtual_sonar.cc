#include "core/sensors/virtual_sonar.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace sonarfleet::sensors {

namespace {

// True when the bearing (laser frame) falls inside the laser's swept span.
bool InLaserSpan(const LaserScan& laser, double bearing_rad) {
  const int n = static_cast<int>(laser.ranges.size());
  if (n == 0) return false;
  const double span = std::abs(laser.angle_increment_rad) * (n - 1);
  if (span >= 2.0 * M_PI - 1e-9) return true;
  const double first = laser.angle_increment_rad >= 0 ? laser.angle_min_rad
                                                      : laser.angle_min_rad + laser.angle_increment_rad * (n - 1);
  // Angle from the span's start, counter-clockwise, in [0, 2 pi).
  double from_start = std::fmod(bearing_rad - first, 2.0 * M_PI);
  if (from_start < 0) from_start += 2.0 * M_PI;
  // Half a beam of slack at each end: the end beams see that far.
  const double slack = 0.5 * std::abs(laser.angle_increment_rad) + 1e-9;
  return from_start <= span + slack || from_start >= 2.0 * M_PI - slack;
}

}  // namespace

double LaserConeCoverage(const LaserScan& laser, const geometry::Pose2& sonar_in_base,
                         const SonarModelOptions& sonar, const VirtualSonarOptions& options) {
  const geometry::Pose2 sonar_in_laser = laser.mount.Inverse() * sonar_in_base;
  const int rays = std::max(1, options.coverage_rays);
  const int distances = std::max(1, options.coverage_distances);
  int inside = 0;
  for (int i = 0; i < rays; ++i) {
    const double a = rays == 1 ? 0.0 : -sonar.half_angle_rad + 2.0 * sonar.half_angle_rad * i / (rays - 1);
    for (int j = 1; j <= distances; ++j) {
      const double d = sonar.max_range_m * j / distances;
      const Eigen::Vector2d p = sonar_in_laser * Eigen::Vector2d(d * std::cos(a), d * std::sin(a));
      inside += InLaserSpan(laser, std::atan2(p.y(), p.x()));
    }
  }
  return static_cast<double>(inside) / (rays * distances);
}

SonarScan VirtualSonarScan(const LaserScan& laser, const std::vector<VirtualSonarMount>& mounts,
                           const SonarModelOptions& sonar, const VirtualSonarOptions& options) {
  SonarScan scan;
  scan.utime = laser.utime;
  scan.min_range_m = sonar.min_range_m;
  scan.max_range_m = sonar.max_range_m;
  scan.half_angle_rad = sonar.half_angle_rad;
  const bool laser_reaches = laser.range_max_m >= sonar.max_range_m;
  // Laser returns as points in the base frame, once.
  std::vector<Eigen::Vector2d> points;
  points.reserve(laser.ranges.size());
  for (size_t i = 0; i < laser.ranges.size(); ++i) {
    const double r = laser.ranges[i];
    if (!(r >= laser.range_min_m) || r > laser.range_max_m) continue;  // invalid ray or no return
    const double a = laser.angle_min_rad + laser.angle_increment_rad * static_cast<double>(i);
    points.push_back(laser.mount * Eigen::Vector2d(r * std::cos(a), r * std::sin(a)));
  }
  const double cos_half = std::cos(sonar.half_angle_rad);
  for (const auto& m : mounts) {
    if (LaserConeCoverage(laser, m.pose, sonar, options) < options.min_cone_coverage) continue;
    const geometry::Pose2 base_to_sonar = m.pose.Inverse();
    double nearest = std::numeric_limits<double>::infinity();
    for (const auto& p : points) {
      const Eigen::Vector2d q = base_to_sonar * p;
      const double d = q.norm();
      // Inside the cone: angle to the axis within the half-angle (x >= d cos(half)).
      if (d > 0 && q.x() >= d * cos_half) nearest = std::min(nearest, d);
    }
    SonarMeasurement reading;
    reading.index = m.index;
    reading.fired_utime = laser.utime;
    if (nearest < sonar.min_range_m) {
      reading.status = SonarStatus::kTooClose;
      reading.range_m = sonar.min_range_m;
    } else if (nearest <= sonar.max_range_m) {
      reading.status = SonarStatus::kValid;
      reading.range_m = nearest;
    } else {
      if (!laser_reaches) continue;  // beyond the laser's reach: unknown, no reading
      reading.status = SonarStatus::kNoEcho;
      reading.range_m = sonar.max_range_m;
    }
    scan.readings.push_back(reading);
  }
  return scan;
}

}  // namespace sonarfleet::sensors
