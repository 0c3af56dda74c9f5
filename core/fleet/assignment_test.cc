#include "core/fleet/assignment.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <numeric>
#include <random>

namespace sonarfleet::fleet {
namespace {

// Exhaustive search: most feasible pairs, then least cost (rows <= cols).
double BruteForce(const Eigen::MatrixXd& c, int* pairs) {
  std::vector<int> perm(c.cols());
  std::iota(perm.begin(), perm.end(), 0);
  double best = kInfeasible;
  int best_pairs = -1;
  do {
    double sum = 0;
    int k = 0;
    for (int r = 0; r < c.rows(); ++r)
      if (std::isfinite(c(r, perm[r]))) {
        sum += c(r, perm[r]);
        ++k;
      }
    if (k > best_pairs || (k == best_pairs && sum < best)) {
      best_pairs = k;
      best = sum;
    }
  } while (std::next_permutation(perm.begin(), perm.end()));
  *pairs = best_pairs;
  return best;
}

TEST(Assignment, GreedyIsNotOptimalButThisIs) {
  // Greedy gives robot 0 task 0 (cost 1), leaving robot 1 with 10: total 11. Optimal: 2 + 3.
  Eigen::MatrixXd c(2, 2);
  c << 1, 2, 3, 10;
  const Assignment a = SolveAssignment(c);
  EXPECT_EQ(a.task_of_robot, (std::vector<int>{1, 0}));
  EXPECT_DOUBLE_EQ(a.total_cost, 5.0);
}

TEST(Assignment, MatchesExhaustiveSearchOnRandomMatrices) {
  std::mt19937 rng(4);
  std::uniform_real_distribution<double> u(0, 100);
  for (int trial = 0; trial < 200; ++trial) {
    const int robots = 1 + trial % 5, tasks = robots + trial % 3;
    Eigen::MatrixXd c(robots, tasks);
    for (int r = 0; r < robots; ++r)
      for (int t = 0; t < tasks; ++t) c(r, t) = (rng() % 5 == 0) ? kInfeasible : u(rng);
    int pairs = 0;
    const double best = BruteForce(c, &pairs);
    const Assignment a = SolveAssignment(c);
    ASSERT_EQ(a.assigned, pairs) << "trial " << trial;
    if (pairs > 0) {
      ASSERT_NEAR(a.total_cost, best, 1e-9) << "trial " << trial;
    }
    std::vector<int> seen;
    for (int t : a.task_of_robot)
      if (t >= 0) seen.push_back(t);
    std::sort(seen.begin(), seen.end());
    ASSERT_TRUE(std::adjacent_find(seen.begin(), seen.end()) == seen.end()) << "a task given twice";
  }
}

TEST(Assignment, MoreRobotsThanTasksAndInfeasiblePairs) {
  Eigen::MatrixXd c(3, 1);
  c << kInfeasible, 7, 3;
  const Assignment a = SolveAssignment(c);
  EXPECT_EQ(a.task_of_robot, (std::vector<int>{-1, -1, 0}));
  Eigen::MatrixXd none(2, 2);
  none << kInfeasible, kInfeasible, kInfeasible, std::nan("");
  EXPECT_EQ(SolveAssignment(none).assigned, 0);
  EXPECT_EQ(SolveAssignment(Eigen::MatrixXd(0, 3)).assigned, 0);
}

}  // namespace
}  // namespace sonarfleet::fleet
