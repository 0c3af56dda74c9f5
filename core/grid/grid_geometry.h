#pragma once
// Placement of a regular 2D grid in the map frame (ROS map_server convention):
// `origin` is the pose of the lower-left corner of cell (0, 0); cell (cx, cy) covers
// [cx, cx+1) x [cy, cy+1) in grid units, cy growing with map y (image rows are flipped
// only by the file I/O).
#include <Eigen/Core>

#include "core/geometry/pose2.h"

namespace sonarfleet::grid {

struct GridGeometry {
  double resolution_m = 0.05;  // edge of one square cell
  geometry::Pose2 origin;      // lower-left corner of cell (0, 0) in the map frame
  int width = 0;               // cells along x
  int height = 0;              // cells along y

  bool Contains(int cx, int cy) const { return cx >= 0 && cy >= 0 && cx < width && cy < height; }
  bool Contains(const Eigen::Vector2i& c) const { return Contains(c.x(), c.y()); }
  int Index(int cx, int cy) const { return cy * width + cx; }
  int num_cells() const { return width * height; }
  double width_m() const { return width * resolution_m; }
  double height_m() const { return height * resolution_m; }

  // Continuous grid coordinates (cells) of a map-frame point.
  Eigen::Vector2d WorldToGrid(const Eigen::Vector2d& p) const;
  // Cell containing a map-frame point (may be outside the grid: check Contains()).
  Eigen::Vector2i WorldToCell(const Eigen::Vector2d& p) const;
  // Map-frame centre of a cell.
  Eigen::Vector2d CellCenter(int cx, int cy) const;

  bool operator==(const GridGeometry& o) const {
    return resolution_m == o.resolution_m && origin.x == o.origin.x && origin.y == o.origin.y &&
           origin.theta == o.origin.theta && width == o.width && height == o.height;
  }
};

}  // namespace sonarfleet::grid
