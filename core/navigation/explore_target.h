#pragma once
// Where to drive to while exploring to localize: a free place far from the estimate, by
// path, and away from where the robot has been. A robot that wanders at random inside one
// of several look-alike rooms can do so for 40 m (the office's offices look alike from
// inside; docs/exploring.md): what tells them apart is outside, through the door. A
// converging estimate fits the last readings, so the map around it is mostly what
// surrounds the robot, even when it is the wrong room; a path planned there to a far place
// leads out of the room in the true world too.
#include <Eigen/Core>
#include <optional>
#include <vector>

#include "core/planning/costmap.h"

namespace sonarfleet::navigation {

struct ExploreTargetOptions {
  double min_path_m = 3.0;     // candidates at least this far by path...
  double max_path_m = 12.0;    // ...and at most this far
  double visited_weight = 2.0;  // score = path metres + weight x distance to the nearest visited point (capped)
  double visited_cap_m = 3.0;
  int stride_cells = 3;        // candidates on every stride-th cell in x and y
};

// The best target (map frame) reachable on `costmap` from `from`, or none (`from` is not
// traversable, or nothing lies between min_path_m and max_path_m). `visited` in the map
// frame. Path metres are the costmap's path cost (clearance cost included) in metres.
std::optional<Eigen::Vector2d> FarExploreTarget(const planning::Costmap& costmap, const Eigen::Vector2d& from,
                                                const std::vector<Eigen::Vector2d>& visited,
                                                const ExploreTargetOptions& options = {});

}  // namespace sonarfleet::navigation
