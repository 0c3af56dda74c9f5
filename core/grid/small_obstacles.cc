#include "core/grid/small_obstacles.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace sonarfleet::grid {

std::vector<uint8_t> SmallObstacleMask(const OccupancyGrid& map, double max_size_m) {
  const GridGeometry& g = map.geometry();
  std::vector<uint8_t> mask(static_cast<size_t>(g.num_cells()), 0);
  if (!(max_size_m > 0.0)) return mask;
  // A blob spanning n cells is n * resolution wide.
  const int max_cells = static_cast<int>(std::floor(max_size_m / g.resolution_m + 1e-9));
  std::vector<uint8_t> seen(mask.size(), 0);
  std::vector<int> blob, stack;
  for (int start = 0; start < g.num_cells(); ++start) {
    if (seen[start] || !map.IsOccupied(start % g.width, start / g.width)) continue;
    blob.clear();
    stack.assign(1, start);
    seen[start] = 1;
    int x0 = g.width, x1 = -1, y0 = g.height, y1 = -1;
    bool small = true;
    while (!stack.empty()) {
      const int i = stack.back();
      stack.pop_back();
      const int cx = i % g.width, cy = i / g.width;
      x0 = std::min(x0, cx), x1 = std::max(x1, cx), y0 = std::min(y0, cy), y1 = std::max(y1, cy);
      small = small && x1 - x0 < max_cells && y1 - y0 < max_cells;
      // A large blob is still walked to the end, so that none of its cells starts a new one.
      if (small) blob.push_back(i);
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          const int nx = cx + dx, ny = cy + dy;
          if (!g.Contains(nx, ny)) continue;
          const int n = g.Index(nx, ny);
          if (seen[n] || !map.IsOccupied(nx, ny)) continue;
          seen[n] = 1;
          stack.push_back(n);
        }
    }
    if (small)
      for (int i : blob) mask[i] = 1;
  }
  return mask;
}

bool HitIsSmallObstacle(const OccupancyGrid& map, const std::vector<uint8_t>& mask, const Eigen::Vector2d& origin,
                        const Eigen::Vector2d& dir, double range_m) {
  const GridGeometry& g = map.geometry();
  // The surface lies half a cell before the centre of the occupied cell that stopped the ray.
  const Eigen::Vector2d p = origin + range_m * dir;
  const Eigen::Vector2i c = g.WorldToCell(p + 0.5 * g.resolution_m * dir);
  double best = std::numeric_limits<double>::infinity();
  bool small = false;
  for (int dy = -1; dy <= 1; ++dy)
    for (int dx = -1; dx <= 1; ++dx) {
      const int cx = c.x() + dx, cy = c.y() + dy;
      if (!g.Contains(cx, cy) || !map.IsOccupied(cx, cy)) continue;
      const double d2 = (g.CellCenter(cx, cy) - p).squaredNorm();
      if (d2 < best) best = d2, small = mask[g.Index(cx, cy)] != 0;
    }
  return small;
}

}  // namespace sonarfleet::grid
