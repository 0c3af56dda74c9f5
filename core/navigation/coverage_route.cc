#include "core/navigation/coverage_route.h"

#include <limits>

#include "core/grid/distance_field.h"

namespace sonarfleet::navigation {

CoverageRoute::CoverageRoute(const grid::OccupancyGrid& solid, const CoverageRouteOptions& o) {
  const grid::DistanceField clearance(solid, [] {
    grid::DistanceFieldOptions d;
    d.unknown_is_occupied = true;
    return d;
  }());
  const grid::GridGeometry& g = solid.geometry();
  for (double y = g.origin.y + o.goal_spacing_m / 2; y < g.origin.y + g.height_m(); y += o.goal_spacing_m)
    for (double x = g.origin.x + o.goal_spacing_m / 2; x < g.origin.x + g.width_m(); x += o.goal_spacing_m)
      if (clearance.At({x, y}) >= o.goal_clearance_m) goals_.emplace_back(x, y);
  visited_.assign(goals_.size(), false);
}

std::optional<Eigen::Vector2d> CoverageRoute::Next(const Eigen::Vector2d& from) {
  int best = -1;
  double best_d = std::numeric_limits<double>::infinity();
  for (size_t i = 0; i < goals_.size(); ++i)
    if (!visited_[i] && (goals_[i] - from).norm() < best_d) best_d = (goals_[i] - from).norm(), best = static_cast<int>(i);
  if (best < 0) return std::nullopt;
  visited_[best] = true;
  ++taken_;
  return goals_[best];
}

}  // namespace sonarfleet::navigation
