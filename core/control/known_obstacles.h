#pragma once
// Obstacles a robot knows of without its sonars, as points in its base frame for the sonar
// avoidance (AvoidanceRequest): the map's occupied cells, and the other robots where they
// say they are. Sonar misses both at times: thin furniture legs fall between the cones, and
// a robot's round body seen off its axis returns nothing (incidence beyond the critical
// angle), so a robot closing in on another from behind and to one side lost it at 5 cm.
#include <Eigen/Core>
#include <vector>

#include "core/geometry/pose2.h"
#include "core/grid/occupancy_grid.h"

namespace sonarfleet::control {

// The occupied cells of `map` within radius_m of the robot, each as its point nearest the
// robot, in the base frame. (Cell centres were up to 3.5 cm beyond the surface at 5 cm
// cells: a robot going around another one in the classroom brushed a desk leg.)
std::vector<Eigen::Vector2d> MapObstaclesNear(const grid::OccupancyGrid& map, const geometry::Pose2& pose_map,
                                              double radius_m);

// Another robot's circular footprint (centre in the map frame) as points on its outline,
// spacing_m apart from the one nearest the robot, in the base frame of pose_map; only the
// points within within_m of the robot and outside its own footprint (own_radius_m: where two
// estimates overlap, those points cannot be real, and they would hold the robot where it
// stands).
std::vector<Eigen::Vector2d> RobotOutlineNear(const Eigen::Vector2d& centre_map, double radius_m,
                                              const geometry::Pose2& pose_map, double own_radius_m,
                                              double within_m, double spacing_m = 0.03);

}  // namespace sonarfleet::control
