#pragma once
// A picture of a run: the map, glass and table tops, each robot's trajectory, its
// sonar echoes and its collisions. Returns an image; the caller writes it.
#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "core/grid/occupancy_grid.h"
#include "core/sensors/range_scene.h"

namespace sonarfleet::viz {

struct RenderRobot {
  std::string id;
  double radius_m = 0.17;
  std::vector<geometry::Pose2> trajectory;  // map frame, in time order
  std::vector<Eigen::Vector2d> echoes;      // map frame points where a sonar echo came from
  std::vector<Eigen::Vector2d> collisions;  // map frame points of collision events
  std::vector<Eigen::Vector2d> goals;       // map frame points where the robot reached a goal
  // The robot's own estimate while it said it was localized; a gap splits the line.
  std::vector<std::vector<Eigen::Vector2d>> estimated;
};

struct RenderInput {
  const grid::OccupancyGrid* map = nullptr;
  std::vector<sensors::Segment> glass;
  std::vector<sensors::Segment> tables;
  std::vector<RenderRobot> robots;
  std::string title;
};

struct RenderOptions {
  int target_width_px = 1400;  // the map is scaled to about this width
  int legend_height_px = 60;
  bool key = true;  // the line explaining trajectories, echoes and collisions
};

// BGR image of the run.
cv::Mat RenderRun(const RenderInput& input, const RenderOptions& options = {});

// Distinct colour for robot number i (BGR).
cv::Scalar RobotColor(int i);

}  // namespace sonarfleet::viz
