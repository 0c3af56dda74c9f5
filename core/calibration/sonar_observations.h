#pragma once
// Pairs every valid sonar reading with the laser lines around the robot at its firing
// instant: the lines of the nearest laser scan, moved over the few ms between the two
// with the (calibrated) wheel odometry, plus the walls of the fused wall map the scan
// does not show (behind the laser), moved into the base frame with the reference pose.
#include <vector>

#include "core/calibration/encoder_track.h"
#include "core/calibration/line_extraction.h"
#include "core/calibration/sonar_extrinsic_calibration.h"
#include "core/calibration/wall_map.h"
#include "core/sensors/measurements.h"

namespace sonarfleet::calibration {

struct SonarObservationOptions {
  LineExtractionOptions lines;
  WallMapOptions walls;
  bool use_wall_map = true;
  // A scan's line is used only when the laser saw the wall within this of the foot of
  // its perpendicular; walls seen only at grazing incidence come from the wall map.
  double face_on_margin_m = 0.3;
  double max_time_offset_s = 0.06;   // a reading is paired with the nearest scan within this
  double max_gap_s = 0.25;           // trajectories are not interpolated across longer gaps
  double reference_std_m = 0.015;    // uncertainty of a wall-map line in the base frame (reference pose noise)
  double same_line_angle_rad = 3.0 * M_PI / 180.0;  // a wall-map line that matches a line of the scan...
  double same_line_offset_m = 0.08;                 // ...is not added twice
};

struct SonarDataset {
  std::vector<SonarObservation> observations;
  std::vector<Line2> walls;  // the wall map, in the frame of the first reference pose
  int num_scans = 0;
  int num_scans_with_lines = 0;
  int num_readings = 0;          // valid sonar readings given
  int num_without_scan = 0;      // no scan close enough in time
  int num_without_pose = 0;      // outside the reference or odometry track
};

// `reference`: base poses in a fixed frame (the SLAM trajectory); `odometry`: base poses
// from the encoders with the calibrated kinematics (any frame), used only over the few ms
// between a scan and a reading. Every scan carries its laser mount.
SonarDataset BuildSonarObservations(const std::vector<sensors::LaserScan>& scans,
                                    const std::vector<sensors::SonarScan>& sonar,
                                    const std::vector<geometry::StampedPose>& reference, const std::vector<geometry::StampedPose>& odometry,
                                    const SonarObservationOptions& options);

}  // namespace sonarfleet::calibration
