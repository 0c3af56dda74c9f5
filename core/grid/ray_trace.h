#pragma once
// The cells a straight segment passes through, in order from its start (Amanatides &
// Woo 1987, "A fast voxel traversal algorithm"). Used by ray-casting map updates.
#include <Eigen/Core>
#include <cmath>
#include <limits>

#include "core/grid/grid_geometry.h"

namespace sonarfleet::grid {

// Calls visit(cx, cy) for every cell the segment from `from` to `to` (map frame) touches,
// starting with from's cell and ending with to's cell; stops early when visit returns
// false. Cells may lie outside the grid: visit checks Contains() if it needs to.
template <typename Visit>
void TraceCells(const GridGeometry& g, const Eigen::Vector2d& from, const Eigen::Vector2d& to, Visit&& visit) {
  const Eigen::Vector2d a = g.WorldToGrid(from), b = g.WorldToGrid(to);
  int cx = static_cast<int>(std::floor(a.x())), cy = static_cast<int>(std::floor(a.y()));
  const int ex = static_cast<int>(std::floor(b.x())), ey = static_cast<int>(std::floor(b.y()));
  const Eigen::Vector2d d = b - a;
  const int sx = d.x() > 0 ? 1 : -1, sy = d.y() > 0 ? 1 : -1;
  constexpr double kInf = std::numeric_limits<double>::infinity();
  // Parameter t in [0, 1] along the segment at which the next x / y cell border is crossed.
  const double dtx = d.x() != 0 ? std::abs(1.0 / d.x()) : kInf;
  const double dty = d.y() != 0 ? std::abs(1.0 / d.y()) : kInf;
  double tx = d.x() != 0 ? (sx > 0 ? (cx + 1 - a.x()) : (a.x() - cx)) * dtx : kInf;
  double ty = d.y() != 0 ? (sy > 0 ? (cy + 1 - a.y()) : (a.y() - cy)) * dty : kInf;
  // |ex - cx| + |ey - cy| steps reach the end cell; the bound guards against rounding.
  const int max_steps = std::abs(ex - cx) + std::abs(ey - cy);
  if (!visit(cx, cy)) return;
  for (int step = 0; step < max_steps; ++step) {
    if (tx < ty) {
      cx += sx;
      tx += dtx;
    } else {
      cy += sy;
      ty += dty;
    }
    if (!visit(cx, cy)) return;
  }
}

}  // namespace sonarfleet::grid
