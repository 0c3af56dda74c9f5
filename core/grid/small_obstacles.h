#pragma once
// Small obstacles in an occupancy grid: posts (desk and table legs, thin columns), the
// 8-connected blobs of occupied cells whose bounding box is at most max_size_m on both
// axes. A sonar's cone hears such a post or not depending on centimetres of position and
// a degree of heading (docs/sonar-posts.md), so range models treat it apart from walls.
#include <cstdint>
#include <vector>

#include "core/grid/occupancy_grid.h"

namespace sonarfleet::grid {

// One byte per map cell (GridGeometry::Index): 1 where an occupied cell belongs to a
// small obstacle, else 0. Unknown cells are not obstacles here; max_size_m <= 0 marks none.
std::vector<uint8_t> SmallObstacleMask(const OccupancyGrid& map, double max_size_m);

// Whether a ray from `origin` along unit `dir` that stopped at a surface `range_m` away
// (sensors::RangeScene::Cast on this map's distance field) stopped at a small obstacle of
// `mask`: the occupied cell nearest the hit point is one (false if none is near).
bool HitIsSmallObstacle(const OccupancyGrid& map, const std::vector<uint8_t>& mask, const Eigen::Vector2d& origin,
                        const Eigen::Vector2d& dir, double range_m);

}  // namespace sonarfleet::grid
