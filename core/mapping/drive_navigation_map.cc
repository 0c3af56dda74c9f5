#include "core/mapping/drive_navigation_map.h"

#include "core/mapping/laser_mapper.h"
#include "core/mapping/sonar_mapper.h"

namespace sonarfleet::mapping {

Result<DriveNavigationMap> MapDriveForNavigation(const grid::GridGeometry& geometry, const robot::RobotModel& model,
                                                 const std::vector<sensors::SonarScan>& sonar,
                                                 const std::vector<sensors::LaserScan>& laser,
                                                 const Trajectory& trajectory, int passes,
                                                 const std::function<void(double)>& progress) {
  if (laser.empty()) return Result<DriveNavigationMap>::Failure("the navigation map needs laser scans: there are none");
  LaserMapper laser_mapper(geometry, LaserMapperOptions{});
  for (const auto& scan : laser) laser_mapper.Integrate(scan, trajectory);
  const auto sonar_layer = BuildSonarMap(geometry, model, NavigationSonarMapperOptions(), sonar, trajectory, passes, progress);
  std::vector<Eigen::Vector2d> path;
  path.reserve(trajectory.size());
  for (const auto& p : trajectory.poses()) path.push_back(p.pose.translation());
  NavigationMapOptions options;
  options.swept_radius_m = model.radius_m;
  auto finished = FinishNavigationMap(sonar_layer->map(), laser_mapper.map(), path, options);
  if (!finished) return Result<DriveNavigationMap>::Failure(finished.error());
  return DriveNavigationMap{laser_mapper.map(), std::move(*finished)};
}

}  // namespace sonarfleet::mapping
