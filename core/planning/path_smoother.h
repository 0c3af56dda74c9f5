#pragma once
// Turns an A* cell path into a drivable map-frame polyline with headings, in two stages:
//  1. shortcutting: from each kept vertex, jump to the farthest later vertex that is in
//     line of sight on the costmap (every touched cell free, so no cut through the
//     inscribed zone) and whose straight segment costs at most (1 + max_cost_increase)
//     times the part of the path it replaces (so it does not trade clearance for length);
//  2. optional gradient smoothing of the shortcut path resampled every
//     resample_spacing_m: each interior point moves by a smoothness term (discrete
//     Laplacian) plus a clearance term along the distance-field gradient where the
//     clearance is below desired_clearance_m (the smoothness and obstacle terms of
//     Dolgov et al., "Path planning for autonomous vehicles in unknown semi-structured
//     environments", IJRR 2010); a move that would make a segment touch a non-free cell
//     is not taken.
// Guarantees: end points unchanged; every segment free on the costmap (given a raw path
// whose segments are, as A*'s are); never longer than the raw path (smoothing that would
// be falls back to the shortcut path, which is never longer by the triangle inequality).
#include <Eigen/Core>
#include <vector>

#include "core/geometry/pose2.h"
#include "core/planning/costmap.h"

namespace sonarfleet::planning {

struct PathSmootherOptions {
  bool shortcut = true;
  double max_cost_increase = 0.05;  // a shortcut may cost this fraction more than what it replaces
  bool smooth = true;
  double resample_spacing_m = 0.10;
  int iterations = 30;                 // at most; stops earlier when no point moves 0.1 mm
  double smoothness_weight = 0.25;     // step along the Laplacian (dimensionless, < 0.5 for stability)
  double clearance_weight = 0.3;       // step along the distance gradient per metre of missing clearance
  double desired_clearance_m = 0.50;   // clearance below which the clearance term pushes
};

struct SmoothedPath {
  std::vector<geometry::Pose2> poses;  // map frame; heading along the path (central difference)
  double length_m = 0.0;
  double cost_m = 0.0;  // sum of Costmap::SegmentCost
};

// Polyline helpers.
double PolylineLength(const std::vector<Eigen::Vector2d>& points);
// Sum of Costmap::SegmentCost over the segments; +inf if one touches a non-free cell.
double PolylineCost(const Costmap& costmap, const std::vector<Eigen::Vector2d>& points);

// Stage 1 alone: a subset of `points` (first and last kept).
std::vector<Eigen::Vector2d> ShortcutPath(const Costmap& costmap, const std::vector<Eigen::Vector2d>& points,
                                          double max_cost_increase);

// Both stages (as enabled in the options) and headings.
SmoothedPath SmoothPath(const Costmap& costmap, const std::vector<Eigen::Vector2d>& points,
                        const PathSmootherOptions& options = {});

}  // namespace sonarfleet::planning
