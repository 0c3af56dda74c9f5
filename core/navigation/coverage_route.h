#pragma once
// A covering route for mapping drives: goals on a regular lattice over a map's free space
// (only points this far from anything solid), visited nearest unvisited first (straight-line
// distance). Shared by the in-process covering drive (sim::RunCoverage) and the rig's online
// survey (calibration-rig drive --mode survey).
#include <optional>
#include <vector>

#include <Eigen/Core>

#include "core/grid/occupancy_grid.h"

namespace sonarfleet::navigation {

struct CoverageRouteOptions {
  double goal_spacing_m = 1.5;     // lattice of goals
  double goal_clearance_m = 0.35;  // only lattice points this far from any occupied or unknown cell
};

class CoverageRoute {
 public:
  CoverageRoute(const grid::OccupancyGrid& solid, const CoverageRouteOptions& options);
  // The nearest unvisited goal to `from`, marked visited; nullopt when all are.
  std::optional<Eigen::Vector2d> Next(const Eigen::Vector2d& from);
  int num_goals() const { return static_cast<int>(goals_.size()); }
  int num_taken() const { return taken_; }

 private:
  std::vector<Eigen::Vector2d> goals_;
  std::vector<bool> visited_;
  int taken_ = 0;
};

}  // namespace sonarfleet::navigation
