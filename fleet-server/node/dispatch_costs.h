#pragma once
// Path costs for dispatch: how far each free robot is from each queued task's target.
// Dispatch asks for every (free robot, queued task) pair; with one A* per pair, one new
// task among 200 idle robots cost the server 200 searches (about 0.3 s of its core on the
// office map, docs/server-scale.md) while STATUS piled up. The costmap graph is undirected
// (planning/heuristic.h), so the cost from a robot to a target is the cost from the target
// to the robot: ONE Dijkstra from the target (planning::ComputeCostFrom) answers every robot,
// and the field is kept for the next rounds (the server's costmap does not change).
// Costs equal the planner's path.cost_m. A robot whose cell is not free (close to a wall:
// the planner moves its start out first) or a target not free is asked of the planner.
#include <Eigen/Core>
#include <cstdint>
#include <list>
#include <utility>
#include <vector>

#include "core/planning/astar_planner.h"
#include "core/planning/costmap.h"

namespace sonarfleet::server {

struct DispatchCostsOptions {
  int cached_targets = 16;  // fields kept (4 bytes per costmap node each)
};

class DispatchCosts {
 public:
  // Keeps references: costmap and planner must outlive this.
  DispatchCosts(const planning::Costmap& costmap, planning::AStarPlanner& planner,
                const DispatchCostsOptions& options = {});
  // Metres-equivalent cost from `from` to `to` (planner's cost_m), +inf when unreachable.
  double Cost(const Eigen::Vector2d& from, const Eigen::Vector2d& to);
  int fields_computed() const { return fields_computed_; }
  int planner_calls() const { return planner_calls_; }

 private:
  double PlannerCost(const Eigen::Vector2d& from, const Eigen::Vector2d& to);
  const std::vector<planning::CostUnits>& FieldFor(int target_node);

  const planning::Costmap& costmap_;
  planning::AStarPlanner& planner_;
  DispatchCostsOptions options_;
  std::list<std::pair<int, std::vector<planning::CostUnits>>> fields_;  // most recent first
  int fields_computed_ = 0, planner_calls_ = 0;
};

}  // namespace sonarfleet::server
