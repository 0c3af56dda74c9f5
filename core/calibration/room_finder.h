#pragma once
// Where the calibration room's walls are, from the rig's own laser SLAM map (issue 3 item 4:
// "the rig plans and drives its own calibration manoeuvre near walls"). The room is taken as
// a rectangle aligned with its dominant wall direction; each of its four sides is found by
// walking parallel rays from the robot through the map until they meet an occupied cell (a
// wall) or a never-observed one (open: the laser has not seen that far yet, so the rig must
// drive closer and look again).
#include <array>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "core/calibration/line_extraction.h"
#include "core/slam/multires_grid.h"

namespace sonarfleet::calibration {

struct RoomFinderOptions {
  double occupied_probability = 0.7;  // a cell at least this likely occupied is a wall
  double step_m = 0.025;              // ray walking step
  double max_distance_m = 20.0;       // a ray that runs this far is open
  int num_rays = 7;                   // parallel rays per side, spread over +-ray_spread_m
  double ray_spread_m = 0.6;
  int min_wall_rays = 3;              // a side is a wall when at least this many rays hit one
  // Cells this close to the robot may never have been observed: the laser's fan (240 deg,
  // mounted ahead of the centre) points away from the robot's own footprint.
  double self_radius_m = 0.35;
};

// The dominant wall direction of lines given in one fixed frame, modulo 90 deg, in
// (-45, 45] deg: the mean of 4 * angle weighted by each line's length x inliers (walls at
// right angles reinforce each other). nullopt without lines.
std::optional<double> DominantWallAxis(const std::vector<Line2>& lines);

struct RoomSide {
  bool wall = false;      // false: open (unknown map reached first) or out of range
  // wall: the nearest wall hit over the rays; open: the median ray's run over observed map
  // (short when nothing was in the laser's range: beams without a return clear nothing).
  double distance_m = 0;
};

// Sides in the order +x, +y, -x, -y of the room frame (the map frame turned by axis_rad).
struct RoomProbe {
  std::array<RoomSide, 4> sides;
  bool closed() const { return sides[0].wall && sides[1].wall && sides[2].wall && sides[3].wall; }
};

// Probes the room around `position` (map frame of `level`).
RoomProbe ProbeRoom(const slam::GridLevel& level, const Eigen::Vector2d& position, double axis_rad,
                    const RoomFinderOptions& options);

// The free interior of a closed probe, in the room frame (turned by axis_rad about the map
// origin): min and max corners. Each wall distance is reduced by half a ray step (the step
// that entered the wall cell went on average that far into it).
struct RoomBox {
  Eigen::Vector2d min = Eigen::Vector2d::Zero(), max = Eigen::Vector2d::Zero();
};
RoomBox RoomInterior(const RoomProbe& probe, const Eigen::Vector2d& position, double axis_rad, double step_m);

}  // namespace sonarfleet::calibration
