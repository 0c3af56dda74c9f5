#pragma once
// Occupancy mapping with a planar laser from known poses (ray casting in log-odds), the
// reference the sonar map is compared with (seed 000 Fig. 4).
#include <cstdint>

#include "core/grid/occupancy_grid.h"
#include "core/mapping/trajectory.h"
#include "core/sensors/measurements.h"

namespace sonarfleet::mapping {

struct LaserMapperOptions {
  double occupied_log_odds = 0.85;  // the cell of a return
  double free_log_odds = -0.4;      // every cell the beam crosses before it
  // A beam without a return clears up to this range (and marks nothing occupied).
  double no_return_clearing_range_m = 4.0;
  float log_odds_min = -2.0f;
  float log_odds_max = 3.5f;
  int beam_step = 1;  // use every n-th beam
  // A beam that meets its surface at a shallow angle runs through that surface's own cells
  // before its end: it does not clear the part of its path within this many cells of the
  // surface, i.e. its last keep / sin(incidence) cells (the surface's direction from the
  // returns of the neighbouring beams, within surface_neighbour_m; without them, its last
  // cell only). Without it, a robot turning on the spot 1.6 m from a wall erased stretches of
  // that wall with its grazing beams. 0: every cell before the return is cleared.
  double grazing_keep_cells = 1.5;
  double surface_neighbour_m = 0.25;
};

struct LaserMapperStats {
  int64_t scans = 0, beams = 0, returns = 0, no_returns = 0;
  int64_t no_pose = 0;   // scans without a trajectory pose at their time
  int64_t invalid = 0;   // NaN ranges, bad scan geometry
};

class LaserMapper {
 public:
  LaserMapper(const grid::GridGeometry& geometry, const LaserMapperOptions& options);

  // The scan's mount (laser in the base frame) places it on the robot.
  void Integrate(const sensors::LaserScan& scan, const geometry::Pose2& robot_in_map);
  void Integrate(const sensors::LaserScan& scan, const Trajectory& trajectory);

  const grid::OccupancyGrid& map() const { return map_; }
  const LaserMapperStats& stats() const { return stats_; }

 private:
  LaserMapperOptions options_;
  grid::OccupancyGrid map_;
  LaserMapperStats stats_;
};

}  // namespace sonarfleet::mapping
