#include "fleet-server/node/dispatch_costs.h"

#include <limits>

#include "core/planning/heuristic.h"

namespace sonarfleet::server {

DispatchCosts::DispatchCosts(const planning::Costmap& costmap, planning::AStarPlanner& planner,
                             const DispatchCostsOptions& options)
    : costmap_(costmap), planner_(planner), options_(options) {}

double DispatchCosts::PlannerCost(const Eigen::Vector2d& from, const Eigen::Vector2d& to) {
  ++planner_calls_;
  const auto plan = planner_.Plan(from, to);
  return plan.ok() ? plan.path.cost_m : std::numeric_limits<double>::infinity();
}

const std::vector<planning::CostUnits>& DispatchCosts::FieldFor(int target_node) {
  for (auto it = fields_.begin(); it != fields_.end(); ++it) {
    if (it->first != target_node) continue;
    fields_.splice(fields_.begin(), fields_, it);
    return fields_.front().second;
  }
  if (static_cast<int>(fields_.size()) >= std::max(1, options_.cached_targets)) fields_.pop_back();
  fields_.emplace_front(target_node, std::vector<planning::CostUnits>());
  planning::ComputeCostFrom(costmap_, target_node, &fields_.front().second);
  ++fields_computed_;
  return fields_.front().second;
}

double DispatchCosts::Cost(const Eigen::Vector2d& from, const Eigen::Vector2d& to) {
  const grid::GridGeometry& geo = costmap_.geometry();
  const Eigen::Vector2i a = geo.WorldToCell(from), b = geo.WorldToCell(to);
  if (!geo.Contains(a) || !geo.Contains(b) || !costmap_.IsTraversable(a.x(), a.y()) ||
      !costmap_.IsTraversable(b.x(), b.y()))
    return PlannerCost(from, to);
  const auto& field = FieldFor(costmap_.Node(b.x(), b.y()));
  const planning::CostUnits c = field[costmap_.Node(a.x(), a.y())];
  if (c == planning::kUnreachable) return std::numeric_limits<double>::infinity();
  return costmap_.UnitsToMeters(c);
}

}  // namespace sonarfleet::server
