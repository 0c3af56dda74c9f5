#include "core/navigation/explore_target.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/planning/heuristic.h"

namespace sonarfleet::navigation {

std::optional<Eigen::Vector2d> FarExploreTarget(const planning::Costmap& costmap, const Eigen::Vector2d& from,
                                                const std::vector<Eigen::Vector2d>& visited,
                                                const ExploreTargetOptions& options) {
  const grid::GridGeometry& g = costmap.geometry();
  const Eigen::Vector2i start = g.WorldToCell(from);
  if (!g.Contains(start) || !costmap.IsTraversable(start.x(), start.y())) return std::nullopt;
  if (!(options.max_path_m >= options.min_path_m) || !(options.max_path_m >= 0.0)) return std::nullopt;
  const double metres_per_unit = g.resolution_m / planning::Costmap::kUnitsPerCell;
  std::vector<planning::CostUnits> cost;
  planning::ComputeCostFrom(costmap, costmap.Node(start.x(), start.y()), &cost, nullptr,
                            static_cast<planning::CostUnits>(std::clamp(options.max_path_m / metres_per_unit, 0.0, 4e9)));
  const int stride = std::max(1, options.stride_cells);
  std::optional<Eigen::Vector2d> best;
  double best_score = -std::numeric_limits<double>::infinity();
  // A path is no shorter than the straight line: only cells within max_path_m of the start
  // can qualify (the same stride lattice as over the whole grid).
  const int reach = static_cast<int>(std::min<double>(g.width + g.height, std::ceil(options.max_path_m / g.resolution_m))) + 1;
  auto first = [&](int lo) { return std::max(0, lo) + (stride - std::max(0, lo) % stride) % stride; };
  const int x_end = std::min(g.width, start.x() + reach + 1), y_end = std::min(g.height, start.y() + reach + 1);
  for (int cy = first(start.y() - reach); cy < y_end; cy += stride)
    for (int cx = first(start.x() - reach); cx < x_end; cx += stride) {
      const planning::CostUnits c = cost[costmap.Node(cx, cy)];
      if (c == planning::kUnreachable) continue;
      const double path_m = c * metres_per_unit;
      if (path_m < options.min_path_m || path_m > options.max_path_m) continue;
      const Eigen::Vector2d p = g.CellCenter(cx, cy);
      double nearest_sq = options.visited_cap_m * options.visited_cap_m;
      for (const Eigen::Vector2d& v : visited) nearest_sq = std::min(nearest_sq, (p - v).squaredNorm());
      const double score = path_m + options.visited_weight * std::sqrt(nearest_sq);
      if (score > best_score) {
        best_score = score;
        best = p;
      }
    }
  return best;
}

}  // namespace sonarfleet::navigation
