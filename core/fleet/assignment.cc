#include "core/fleet/assignment.h"

#include <algorithm>
#include <cmath>

namespace sonarfleet::fleet {

Assignment SolveAssignment(const Eigen::MatrixXd& cost) {
  const int robots = static_cast<int>(cost.rows()), tasks = static_cast<int>(cost.cols());
  Assignment out;
  out.task_of_robot.assign(robots, -1);
  if (robots == 0 || tasks == 0) return out;
  // Infeasible pairs get a penalty larger than any sum of feasible costs, so the solver
  // first maximises feasible pairs; such pairs are dropped from the result.
  double max_cost = 0.0;
  for (int r = 0; r < robots; ++r)
    for (int t = 0; t < tasks; ++t)
      if (std::isfinite(cost(r, t))) max_cost = std::max(max_cost, cost(r, t));
  const double penalty = (max_cost + 1.0) * (std::min(robots, tasks) + 1);
  // Square n x n with zero-cost dummy rows/columns; rows = robots.
  const int n = std::max(robots, tasks);
  auto c = [&](int r, int t) {
    if (r >= robots || t >= tasks) return 0.0;
    const double v = cost(r, t);
    return std::isfinite(v) ? v : penalty;
  };
  // Potentials u (rows), v (columns); p[j] = row matched to column j (1-based, 0 = none).
  std::vector<double> u(n + 1, 0.0), v(n + 1, 0.0);
  std::vector<int> p(n + 1, 0), way(n + 1, 0);
  for (int i = 1; i <= n; ++i) {
    p[0] = i;
    int j0 = 0;
    std::vector<double> minv(n + 1, std::numeric_limits<double>::infinity());
    std::vector<char> used(n + 1, 0);
    do {
      used[j0] = 1;
      const int i0 = p[j0];
      double delta = std::numeric_limits<double>::infinity();
      int j1 = 0;
      for (int j = 1; j <= n; ++j) {
        if (used[j]) continue;
        const double cur = c(i0 - 1, j - 1) - u[i0] - v[j];
        if (cur < minv[j]) {
          minv[j] = cur;
          way[j] = j0;
        }
        if (minv[j] < delta) {
          delta = minv[j];
          j1 = j;
        }
      }
      for (int j = 0; j <= n; ++j) {
        if (used[j]) {
          u[p[j]] += delta;
          v[j] -= delta;
        } else {
          minv[j] -= delta;
        }
      }
      j0 = j1;
    } while (p[j0] != 0);
    do {
      const int j1 = way[j0];
      p[j0] = p[j1];
      j0 = j1;
    } while (j0 != 0);
  }
  for (int j = 1; j <= n; ++j) {
    const int r = p[j] - 1, t = j - 1;
    if (r < robots && t < tasks && std::isfinite(cost(r, t))) {
      out.task_of_robot[r] = t;
      out.total_cost += cost(r, t);
      ++out.assigned;
    }
  }
  return out;
}

}  // namespace sonarfleet::fleet
