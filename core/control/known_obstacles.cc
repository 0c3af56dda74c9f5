#include "core/control/known_obstacles.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

namespace sonarfleet::control {

std::vector<Eigen::Vector2d> MapObstaclesNear(const grid::OccupancyGrid& map, const geometry::Pose2& pose_map,
                                              double radius_m) {
  std::vector<Eigen::Vector2d> points;
  const grid::GridGeometry& g = map.geometry();
  const Eigen::Vector2i c = g.WorldToCell(pose_map.translation());
  const int n = static_cast<int>(std::ceil(radius_m / g.resolution_m));
  const geometry::Pose2 to_base = pose_map.Inverse();
  // The cell's point nearest the robot: its centre moved toward the robot, up to half a
  // cell along each of the grid's axes.
  const Eigen::Rotation2Dd grid_axes(g.origin.theta);
  const double half = 0.5 * g.resolution_m;
  for (int cy = c.y() - n; cy <= c.y() + n; ++cy)
    for (int cx = c.x() - n; cx <= c.x() + n; ++cx) {
      if (!map.IsOccupied(cx, cy)) continue;
      const Eigen::Vector2d centre = g.CellCenter(cx, cy);
      const Eigen::Vector2d to_robot = (grid_axes.inverse() * (pose_map.translation() - centre)).cwiseMax(-half).cwiseMin(half);
      const Eigen::Vector2d p = to_base * (centre + grid_axes * to_robot);
      if (p.norm() <= radius_m) points.push_back(p);
    }
  return points;
}

std::vector<Eigen::Vector2d> RobotOutlineNear(const Eigen::Vector2d& centre_map, double radius_m,
                                              const geometry::Pose2& pose_map, double own_radius_m,
                                              double within_m, double spacing_m) {
  std::vector<Eigen::Vector2d> points;
  if (!(radius_m > 0.0) || !(spacing_m > 0.0)) return points;
  const Eigen::Vector2d centre = pose_map.Inverse() * centre_map;
  if (centre.norm() > within_m + radius_m) return points;
  const int n = std::max(8, static_cast<int>(std::ceil(2.0 * M_PI * radius_m / spacing_m)));
  // From the point nearest the robot, so that it is one of them.
  const double toward = std::atan2(-centre.y(), -centre.x());
  for (int k = 0; k < n; ++k) {
    const double a = toward + 2.0 * M_PI * k / n;
    const Eigen::Vector2d p = centre + radius_m * Eigen::Vector2d(std::cos(a), std::sin(a));
    if (p.norm() <= within_m && p.norm() >= own_radius_m) points.push_back(p);
  }
  return points;
}

}  // namespace sonarfleet::control
