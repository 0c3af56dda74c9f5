#include "core/fleet/proximity_speed.h"

#include <cmath>

namespace sonarfleet::fleet {

double ProximitySpeedCap(const geometry::Pose2& pose, const std::vector<Eigen::Vector2d>& others,
                         const ProximitySpeedOptions& options) {
  if (!(options.max_v_mps > 0.0)) return 0.0;
  const geometry::Pose2 to_base = pose.Inverse();
  for (const Eigen::Vector2d& o : others) {
    const Eigen::Vector2d b = to_base * o;
    if (b.norm() > options.near_m || b.norm() < 1e-9) continue;
    if (std::abs(std::atan2(b.y(), b.x())) <= options.ahead_half_angle_rad) return options.max_v_mps;
  }
  return 0.0;
}

}  // namespace sonarfleet::fleet
