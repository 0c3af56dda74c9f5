#pragma once
// The navigation map of one drive with known poses, as `calibration-rig map` makes it for
// the fleet: the laser map of the drive's scans, the sonar layer
// (NavigationSonarMapperOptions, `passes` passes) and FinishNavigationMap over the path,
// with the robot's own footprint swept clear. localize-real builds the real CARMEN logs'
// maps with the same call, so they are the maps a deployed fleet would localize on.
#include <functional>
#include <vector>

#include "core/common/result.h"
#include "core/grid/occupancy_grid.h"
#include "core/mapping/navigation_map.h"
#include "core/mapping/trajectory.h"
#include "core/robot/robot_model.h"
#include "core/sensors/measurements.h"

namespace sonarfleet::mapping {

struct DriveNavigationMap {
  grid::OccupancyGrid laser;  // the laser map on its own
  NavigationMap navigation;
};

// `laser` must not be empty (else an error saying so). `progress` (optional) sees the sonar
// layer's progress, 0..1.
Result<DriveNavigationMap> MapDriveForNavigation(const grid::GridGeometry& geometry, const robot::RobotModel& model,
                                                 const std::vector<sensors::SonarScan>& sonar,
                                                 const std::vector<sensors::LaserScan>& laser,
                                                 const Trajectory& trajectory, int passes,
                                                 const std::function<void(double)>& progress = {});

}  // namespace sonarfleet::mapping
