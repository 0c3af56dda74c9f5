#pragma once
// Refines a laser SLAM trajectory on the straight walls of the calibration room: walls
// fused from the scans' own lines, then every pose and every wall estimated together
// (point-to-line least squares, poses eliminated per scan). A grid scan matcher
// snaps surfaces to its cells: on the 5 cm grid the SLAM trajectory of the calibration run
// comes out 0.3-0.7 % too large (docs/calibration.md), and a uniform scale error of the
// reference is exactly a uniform error of both wheel radii and the baseline. Lines fitted
// to the raw points have no grid, so the refined trajectory has the laser's metric scale.
#include <vector>

#include "core/calibration/encoder_track.h"
#include "core/calibration/line_extraction.h"
#include "core/calibration/wall_map.h"
#include "core/sensors/measurements.h"

namespace sonarfleet::calibration {

struct WallRefinementOptions {
  LineExtractionOptions lines;
  WallMapOptions walls;
  int rounds = 3;                    // associations of points to walls are redone per round
  int iterations = 5;                // joint Gauss-Newton iterations per round
  double max_point_distance_m = 0.08;  // a point farther from every wall is not used
  double extent_margin_m = 0.2;      // a point must lie within the wall's extent + this
  int point_stride = 2;              // every n-th beam
  int min_points = 40;               // fewer associated points: the scan keeps its pose
  double point_sigma_m = 0.01;       // laser range noise: weights the points
  double prior_sigma_m = 0.05;       // pull to the input pose (keeps a one-wall view's
  double prior_sigma_rad = 0.02;     //   unconstrained direction where SLAM put it)
};

struct WallRefinementStats {
  int scans = 0;
  int refined = 0;     // poses moved by the refinement in the last round
  int kept = 0;        // too few points on walls: input pose kept
  int walls = 0;
  double mean_correction_m = 0.0;  // mean |refined - input| translation
};

// `scans` and `trajectory` in time order; a scan gets the trajectory pose with its exact
// utime (scans without one are ignored). Returns the trajectory with every pose that could
// be aligned replaced (same times, same frame).
std::vector<geometry::StampedPose> RefineTrajectoryOnWalls(const std::vector<sensors::LaserScan>& scans,
                                               const std::vector<geometry::StampedPose>& trajectory,
                                               const WallRefinementOptions& options, WallRefinementStats* stats);

}  // namespace sonarfleet::calibration
