#include "core/grid/grid_geometry.h"

#include <cmath>

namespace sonarfleet::grid {

Eigen::Vector2d GridGeometry::WorldToGrid(const Eigen::Vector2d& p) const {
  // Hot path (ray casting, likelihood lookups): most maps have an unrotated origin.
  if (origin.theta == 0.0) return {(p.x() - origin.x) / resolution_m, (p.y() - origin.y) / resolution_m};
  return (origin.Inverse() * p) / resolution_m;
}

Eigen::Vector2i GridGeometry::WorldToCell(const Eigen::Vector2d& p) const {
  const Eigen::Vector2d g = WorldToGrid(p);
  return {static_cast<int>(std::floor(g.x())), static_cast<int>(std::floor(g.y()))};
}

Eigen::Vector2d GridGeometry::CellCenter(int cx, int cy) const {
  if (origin.theta == 0.0) return {origin.x + (cx + 0.5) * resolution_m, origin.y + (cy + 0.5) * resolution_m};
  return origin * Eigen::Vector2d((cx + 0.5) * resolution_m, (cy + 0.5) * resolution_m);
}

}  // namespace sonarfleet::grid
