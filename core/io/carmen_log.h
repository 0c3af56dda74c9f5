#pragma once
// CARMEN log files (Carnegie Mellon Robot Navigation Toolkit), plain or gzip:
//   FLASER n r1..rn x y theta odom_x odom_y odom_theta timestamp host logger_timestamp
//   ROBOTLASER1 type start_angle fov resolution max_range accuracy remission_mode
//               n r1..rn m rem1..remm laser_x laser_y laser_theta robot_x robot_y robot_theta
//               tv rv forward_safety side_safety turn_axis timestamp host logger_timestamp
//   ODOM x y theta tv rv accel timestamp host logger_timestamp
// Metres and radians. Other lines (PARAM, NEFF, SYNC, comments) are counted and skipped.
//
// Odometry. In "corrected" logs (../shared/data/carmen-corrected) each FLASER pose is the
// SLAM-corrected pose, and the ODOM line right after it resets odometry to that pose. Read
// as a stream, such ODOM lines leak the reference into the odometry. The parser therefore
// keeps one continuous raw odometry frame: an ODOM line that follows a laser line and
// equals that line's pose (a reset) only re-anchors the frame, so the raw step between
// scans k-1 and k is inverse(reset after k-1) * (ODOM just before k), as the data README
// prescribes. In a log without resets this changes nothing.
#include <cstddef>
#include <string>
#include <vector>

#include "core/common/result.h"
#include "core/geometry/pose2.h"

namespace sonarfleet::io {

struct CarmenScan {
  double timestamp_s = 0.0;
  double angle_min_rad = 0.0;        // first beam, in the laser frame (x forward)
  double angle_increment_rad = 0.0;  // beams run right to left (counter-clockwise)
  double max_range_m = 0.0;          // 0 when the log does not say
  std::vector<float> ranges_m;
  geometry::Pose2 laser_offset;      // laser in the robot frame (ROBOTLASER1; else identity)
  geometry::Pose2 logged_pose;       // the pose written on the laser line (corrected logs: the reference)
  geometry::Pose2 odometry;          // raw odometry at the scan, in the continuous frame
  // How many CarmenLog::odometry entries precede this scan in the file. Timestamps cannot
  // restore that order: Intel's go backwards at places and CSAIL's carry 6 digits.
  size_t odometry_before = 0;
};

struct CarmenOdometry {
  double timestamp_s = 0.0;
  geometry::Pose2 pose;              // continuous raw frame (resets removed)
  double v_mps = 0.0;
  double omega_radps = 0.0;
};

struct CarmenLog {
  std::vector<CarmenScan> scans;
  std::vector<CarmenOdometry> odometry;  // every non-reset ODOM line, in file order
  int resets_removed = 0;                // ODOM lines recognised as resets to a laser pose
  int lines_skipped = 0;                 // lines of other kinds (PARAM, NEFF, ...)
};

// Beam geometry of an FLASER line with n beams spanning 180 degrees: odd n (181, 361)
// includes both ends; even n (180, 360) has n steps of 180/n degrees from -90.
void FlaserBeamGeometry(int num_beams, double* angle_min_rad, double* angle_increment_rad);

// Parses log text; `source` names it in errors. A malformed FLASER/ROBOTLASER1/ODOM line
// is an error "<source>:<line>: <what>" (no partial log is returned).
Result<CarmenLog> ParseCarmenLogText(const std::string& text, const std::string& source);

// Reads a file, gunzipping it when it is gzip (by content, not by name).
Result<CarmenLog> LoadCarmenLog(const std::string& path);

}  // namespace sonarfleet::io
