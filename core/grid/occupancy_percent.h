#pragma once
// nav_msgs/OccupancyGrid-style cells: one int8 per cell, -1 = unknown, 0..100 = occupancy
// probability in percent, row-major from the lower-left cell (index cy * width + cx).
// ROS publishes maps this way and our maps travel this way over LCM.
#include <cstdint>
#include <vector>

#include "core/grid/occupancy_grid.h"

namespace sonarfleet::grid {

inline constexpr int8_t kPercentUnknown = -1;

// Log-odds a percent value stands for: -1 (and anything outside [0, 100], which nav2's
// map_saver also treats as unknown) -> 0; otherwise logit(percent / 100) clamped to the
// options' range, so 0 and 100 land on the clamps. 50 % is log-odds 0, i.e. unknown.
float PercentToLogOdds(int8_t percent, const OccupancyGridOptions& options);

// The State() a cell holding `percent` has in a grid with `options`.
CellState PercentState(int8_t percent, const OccupancyGridOptions& options);

// One value per cell: log-odds 0 -> -1, the clamps -> 0 and 100, others the rounded
// probability. Rounding can move a cell next to a threshold across it, so such a value is
// nudged by the fewest percent that keep the cell's State() under the grid's own options:
// FromOccupancyPercent(geometry, ToOccupancyPercent(g), g.options()) has g's states.
std::vector<int8_t> ToOccupancyPercent(const OccupancyGrid& grid);

// The inverse. `cells` must hold geometry.num_cells() values (asserted; in release builds
// missing cells stay unknown). Callers decoding a message check the size first.
OccupancyGrid FromOccupancyPercent(const GridGeometry& geometry, const std::vector<int8_t>& cells,
                                   const OccupancyGridOptions& options = {});

}  // namespace sonarfleet::grid
