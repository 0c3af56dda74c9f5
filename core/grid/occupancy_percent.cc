#include "core/grid/occupancy_percent.h"

#include <algorithm>
#include <array>
#include <cassert>
#include <cmath>
#include <cstddef>

namespace sonarfleet::grid {

namespace {

constexpr int kNumStates = 3;

int StateIndex(CellState s) { return static_cast<int>(s); }

// nearest[state][k]: the percent closest to k whose state is `state` (-1 if none), so
// that ToOccupancyPercent() needs no search per cell.
using NearestTable = std::array<std::array<int8_t, 101>, kNumStates>;

NearestTable MakeNearestTable(const OccupancyGridOptions& options) {
  std::array<CellState, 101> state_of{};
  for (int k = 0; k <= 100; ++k) state_of[k] = PercentState(static_cast<int8_t>(k), options);
  NearestTable nearest{};
  for (int s = 0; s < kNumStates; ++s) {
    for (int k = 0; k <= 100; ++k) {
      int8_t best = kPercentUnknown;
      for (int d = 0; d <= 100 && best == kPercentUnknown; ++d) {
        if (k + d <= 100 && StateIndex(state_of[k + d]) == s) {
          best = static_cast<int8_t>(k + d);
        } else if (k - d >= 0 && StateIndex(state_of[k - d]) == s) {
          best = static_cast<int8_t>(k - d);
        }
      }
      nearest[s][k] = best;
    }
  }
  return nearest;
}

}  // namespace

float PercentToLogOdds(int8_t percent, const OccupancyGridOptions& options) {
  if (percent < 0 || percent > 100) return 0.f;
  return std::clamp(ProbabilityToLogOdds(percent / 100.0), options.log_odds_min,
                    options.log_odds_max);
}

CellState PercentState(int8_t percent, const OccupancyGridOptions& options) {
  // A one-cell grid applies exactly the thresholds (and their strictness) a real grid does.
  GridGeometry one_cell;
  one_cell.resolution_m = 1.0;
  one_cell.width = 1;
  one_cell.height = 1;
  OccupancyGrid probe(one_cell, options);
  probe.SetLogOdds(0, 0, PercentToLogOdds(percent, options));
  return probe.State(0, 0);
}

std::vector<int8_t> ToOccupancyPercent(const OccupancyGrid& grid) {
  const OccupancyGridOptions& options = grid.options();
  const NearestTable nearest = MakeNearestTable(options);
  std::vector<int8_t> cells(static_cast<size_t>(std::max(0, grid.geometry().num_cells())),
                            kPercentUnknown);
  for (int cy = 0; cy < grid.height(); ++cy) {
    for (int cx = 0; cx < grid.width(); ++cx) {
      const float l = grid.LogOdds(cx, cy);
      if (l == 0.f) continue;  // the grid's "never observed"
      int k;
      if (l >= options.log_odds_max) {
        k = 100;
      } else if (l <= options.log_odds_min) {
        k = 0;
      } else {
        k = static_cast<int>(std::lround(100.0 * LogOddsToProbability(l)));
      }
      cells[grid.geometry().Index(cx, cy)] = nearest[StateIndex(grid.State(cx, cy))][k];
    }
  }
  return cells;
}

OccupancyGrid FromOccupancyPercent(const GridGeometry& geometry, const std::vector<int8_t>& cells,
                                   const OccupancyGridOptions& options) {
  assert(static_cast<int>(cells.size()) == geometry.num_cells());
  std::array<float, 256> log_odds_of{};
  for (int v = -128; v < 128; ++v) {
    log_odds_of[static_cast<uint8_t>(v)] = PercentToLogOdds(static_cast<int8_t>(v), options);
  }
  OccupancyGrid grid(geometry, options);
  const int n = std::min(geometry.num_cells(), static_cast<int>(cells.size()));
  for (int i = 0; i < n; ++i) {
    const float l = log_odds_of[static_cast<uint8_t>(cells[i])];
    if (l != 0.f) grid.SetLogOdds(i % geometry.width, i / geometry.width, l);
  }
  return grid;
}

}  // namespace sonarfleet::grid
