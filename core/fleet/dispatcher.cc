#include "core/fleet/dispatcher.h"

#include <cmath>

#include "core/fleet/assignment.h"

namespace sonarfleet::fleet {

std::vector<Dispatch> PlanDispatch(const std::vector<RobotView>& free_robots,
                                   const std::vector<const TaskRecord*>& queue, const CostFunction& cost) {
  std::vector<Dispatch> out;
  std::vector<const RobotView*> robots;
  for (const auto& r : free_robots) robots.push_back(&r);
  size_t level_begin = 0;
  while (level_begin < queue.size() && !robots.empty()) {
    size_t level_end = level_begin;
    while (level_end < queue.size() && queue[level_end]->spec.priority == queue[level_begin]->spec.priority)
      ++level_end;
    Eigen::MatrixXd c(robots.size(), level_end - level_begin);
    for (size_t r = 0; r < robots.size(); ++r) {
      for (size_t t = level_begin; t < level_end; ++t) {
        const TaskSpec& spec = queue[t]->spec;
        const bool allowed = spec.robot_id.empty() || spec.robot_id == robots[r]->id;
        const double v = allowed ? cost(*robots[r], spec) : kInfeasible;
        const double retry = queue[t]->requeued_from == robots[r]->id ? kRetryElsewhereCost : 0.0;
        c(r, t - level_begin) = std::isfinite(v) && v >= 0 ? v + retry : kInfeasible;
      }
    }
    const Assignment a = SolveAssignment(c);
    std::vector<const RobotView*> left;
    for (size_t r = 0; r < robots.size(); ++r) {
      const int t = a.task_of_robot[r];
      if (t < 0) {
        left.push_back(robots[r]);
        continue;
      }
      out.push_back({queue[level_begin + t]->spec.id, robots[r]->id, c(r, t)});
    }
    robots.swap(left);
    level_begin = level_end;
  }
  return out;
}

}  // namespace sonarfleet::fleet
