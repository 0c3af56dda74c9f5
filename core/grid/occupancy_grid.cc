#include "core/grid/occupancy_grid.h"

#include <algorithm>
#include <cassert>
#include <cmath>

namespace sonarfleet::grid {

float ProbabilityToLogOdds(double p) {
  p = std::clamp(p, 1e-6, 1.0 - 1e-6);
  return static_cast<float>(std::log(p / (1.0 - p)));
}

double LogOddsToProbability(float l) { return 1.0 - 1.0 / (1.0 + std::exp(static_cast<double>(l))); }

OccupancyGrid::OccupancyGrid(const GridGeometry& geometry, const OccupancyGridOptions& options)
    : geometry_(geometry),
      options_(options),
      log_odds_(static_cast<size_t>(std::max(0, geometry.num_cells())), 0.f),
      occupied_log_odds_(ProbabilityToLogOdds(options.occupied_threshold)),
      free_log_odds_(ProbabilityToLogOdds(options.free_threshold)) {
  assert(geometry.width >= 0 && geometry.height >= 0 && geometry.resolution_m > 0);
}

void OccupancyGrid::SetLogOdds(int cx, int cy, float l) {
  log_odds_[geometry_.Index(cx, cy)] = std::clamp(l, options_.log_odds_min, options_.log_odds_max);
}

void OccupancyGrid::AddLogOdds(int cx, int cy, float delta) {
  float& l = log_odds_[geometry_.Index(cx, cy)];
  l = std::clamp(l + delta, options_.log_odds_min, options_.log_odds_max);
}

CellState OccupancyGrid::State(int cx, int cy) const {
  if (!geometry_.Contains(cx, cy)) return CellState::kUnknown;
  const float l = LogOdds(cx, cy);
  if (l > occupied_log_odds_) return CellState::kOccupied;
  if (l < free_log_odds_) return CellState::kFree;
  return CellState::kUnknown;
}

CellState OccupancyGrid::StateAt(const Eigen::Vector2d& p) const {
  const Eigen::Vector2i c = geometry_.WorldToCell(p);
  return State(c.x(), c.y());
}

}  // namespace sonarfleet::grid
