#pragma once
// Straight lines in a laser scan by split-and-merge (Nguyen et al. 2005, the routine
// seed 000 IV uses to find the dominant line), each refitted by least squares
// (cv::fitLine).
#include <optional>
#include <vector>

#include <Eigen/Core>

#include "core/geometry/pose2.h"
#include "core/sensors/measurements.h"

namespace sonarfleet::calibration {

// The line n . q = d of the frame it is expressed in, n a unit normal pointing away from
// that frame's origin (d >= 0), with the extent of the points that support it.
struct Line2 {
  Eigen::Vector2d normal = Eigen::Vector2d::UnitX();
  double offset_m = 0.0;
  Eigen::Vector2d a = Eigen::Vector2d::Zero();  // endpoints: first and last point projected
  Eigen::Vector2d b = Eigen::Vector2d::Zero();
  int num_inliers = 0;   // points within split_distance_m
  double rms_m = 0.0;    // RMS distance of its points to the line
  double std_m = 0.0;    // uncertainty of the line's position where a sensor meets it (0: negligible)
  double length() const { return (b - a).norm(); }
};

struct LineExtractionOptions {
  double split_distance_m = 0.05;   // a point farther than this from the chord splits it
  // Neighbouring pieces are merged back when their fits agree this well (a noisy point
  // may have split one wall).
  double merge_angle_rad = 2.0 * M_PI / 180.0;
  double merge_offset_m = 0.03;
  double max_gap_m = 0.15;          // consecutive points farther apart start a new cluster...
  double max_gap_per_m = 0.05;      // ...plus this much per metre of range (beams spread)
  int min_points = 12;
  double min_length_m = 0.3;
};

// Returns points of the valid beams (range within [range_min, range_max]) in the laser
// frame, in beam order.
std::vector<Eigen::Vector2d> ScanPoints(const sensors::LaserScan& scan);

// Lines of an ordered point sequence (a scan), longest supported first.
std::vector<Line2> ExtractLines(const std::vector<Eigen::Vector2d>& points, const LineExtractionOptions& options);

// The line with the most inliers; nullopt when there is none.
std::optional<Line2> DominantLine(const std::vector<Line2>& lines);

// The same line expressed in another frame: `frame_from_line` maps points of the line's
// frame into the new one (e.g. the laser mount maps laser points into the base frame).
Line2 TransformLine(const Line2& line, const geometry::Pose2& frame_from_line);

}  // namespace sonarfleet::calibration
