#pragma once
// Euclidean distance (m) from every cell centre to the nearest occupied cell, through
// cv::distanceTransform. Used by the simulator's ray casting (sphere tracing), by
// likelihood-field models and by costmap inflation.
#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "core/grid/occupancy_grid.h"

namespace sonarfleet::grid {

struct DistanceFieldOptions {
  bool unknown_is_occupied = false;  // true: unexplored space counts as an obstacle
  double max_distance_m = 1e9;       // distances are clamped to this
};

class DistanceField {
 public:
  DistanceField() = default;
  explicit DistanceField(const OccupancyGrid& grid, const DistanceFieldOptions& options = {});

  const GridGeometry& geometry() const { return geometry_; }
  // Distance at a cell centre; 0 outside the grid (outside counts as an obstacle).
  float AtCell(int cx, int cy) const {
    return geometry_.Contains(cx, cy) ? distance_m_.at<float>(cy, cx) : 0.f;
  }
  // Bilinear interpolation between cell centres; 0 outside the grid.
  double At(const Eigen::Vector2d& p) const;
  // Gradient (dimensionless, points away from the nearest obstacle) by central
  // differences of At(); zero where undefined.
  Eigen::Vector2d Gradient(const Eigen::Vector2d& p) const;
  // Row cy, column cx, CV_32F, metres.
  const cv::Mat& image() const { return distance_m_; }

 private:
  GridGeometry geometry_;
  cv::Mat distance_m_;
};

}  // namespace sonarfleet::grid
