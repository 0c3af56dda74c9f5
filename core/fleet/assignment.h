#pragma once
// Optimal assignment of tasks to robots (Kuhn 1955, Munkres 1957: the Hungarian method,
// O(n^2 m) with potentials). cost(r, t) is robot r's estimated cost for task t
// (e.g. path length / speed); kInfeasible marks pairs that must not be chosen (unreachable
// goal, robot not allowed). Rectangular matrices are fine: with more robots than tasks
// some robots stay free, with more tasks than robots some tasks wait.
#include <Eigen/Core>
#include <limits>
#include <vector>

namespace sonarfleet::fleet {

inline constexpr double kInfeasible = std::numeric_limits<double>::infinity();

struct Assignment {
  std::vector<int> task_of_robot;  // per robot: task index or -1
  double total_cost = 0.0;         // sum over assigned pairs
  int assigned = 0;
};

// Maximises the number of feasible pairs first, then minimises their total cost.
// Costs must be >= 0 or kInfeasible; NaN counts as kInfeasible.
Assignment SolveAssignment(const Eigen::MatrixXd& cost);

}  // namespace sonarfleet::fleet
