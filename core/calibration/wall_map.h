#pragma once
// The straight walls of the calibration room in a fixed frame, fused from the lines of
// every laser scan placed with the reference trajectory. A sonar pointing where the
// laser cannot see at that instant (behind the robot: the URG-04LX covers 240 deg) still
// gets the wall its cone points at, moved into the base frame with the reference pose.
#include <vector>

#include "core/calibration/encoder_track.h"
#include "core/calibration/line_extraction.h"

namespace sonarfleet::calibration {

struct WallMapOptions {
  double merge_angle_rad = 3.0 * M_PI / 180.0;  // lines this parallel...
  double merge_offset_m = 0.08;                 // ...and this close are one wall
  int min_scans = 5;                            // walls seen in fewer scans are dropped
  double min_length_m = 0.5;
};

// `lines_in_world[k]`: the lines of scan k in the fixed frame. Returns the walls with
// the inlier-weighted mean normal and offset (num_inliers: total support, endpoints: the
// union of the extents seen). The offset keeps the sign of the fixed frame: normals are
// not re-oriented, so transform with TransformLine before use.
std::vector<Line2> FuseWalls(const std::vector<std::vector<Line2>>& lines_in_world, const WallMapOptions& options);

}  // namespace sonarfleet::calibration
