#include "core/localization/known_robots.h"

#include <algorithm>
#include <cmath>

namespace sonarfleet::localization {

bool EchoFromKnownRobot(const geometry::Pose2& sensor, double half_angle_rad, double range_m,
                        const std::vector<KnownRobot>& robots, double tolerance_m) {
  for (const auto& r : robots) {
    const Eigen::Vector2d to = r.position - sensor.translation();
    const double d = to.norm();
    if (d <= r.radius_m) {
      if (range_m <= tolerance_m) return true;  // the sensor touches it
      continue;
    }
    // The footprint spans +-asin(R / d) around its bearing; the cone +-half_angle.
    const double bearing = std::abs(geometry::NormalizeAngle(std::atan2(to.y(), to.x()) - sensor.theta));
    if (bearing - std::asin(std::min(1.0, r.radius_m / d)) > half_angle_rad) continue;
    // The echo comes from the near side (d - R), or from its flank seen at the cone's edge (up to d).
    if (range_m >= d - r.radius_m - tolerance_m && range_m <= d + tolerance_m) return true;
  }
  return false;
}

}  // namespace sonarfleet::localization
