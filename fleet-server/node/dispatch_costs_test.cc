#include "fleet-server/node/dispatch_costs.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "core/common/testing/test_grids.h"
#include "core/planning/heuristic.h"

namespace sonarfleet::server {
namespace {

TEST(DispatchCostsTest, EqualsThePlannersCostForEveryPair) {
  const grid::OccupancyGrid map = testing_support::LRoom();
  const planning::Costmap costmap(map);
  const planning::LandmarkHeuristic landmarks(costmap);
  planning::AStarPlanner planner(costmap, &landmarks);
  DispatchCosts costs(costmap, planner);
  std::mt19937 rng(5);
  const grid::GridGeometry& geo = costmap.geometry();
  std::uniform_real_distribution<double> x(0, geo.width_m()), y(0, geo.height_m());
  auto point = [&] {
    return Eigen::Vector2d(geo.origin.x + x(rng), geo.origin.y + y(rng));
  };
  std::vector<Eigen::Vector2d> targets, robots;
  while (targets.size() < 3) {
    const Eigen::Vector2d p = point();
    const Eigen::Vector2i c = geo.WorldToCell(p);
    if (costmap.IsTraversable(c.x(), c.y())) targets.push_back(p);
  }
  for (int i = 0; i < 60; ++i) robots.push_back(point());  // some in walls or near them
  int compared = 0, infinite = 0;
  for (const auto& t : targets) {
    for (const auto& r : robots) {
      const double fast = costs.Cost(r, t);
      const auto plan = planner.Plan(r, t);
      if (!plan.ok()) {
        EXPECT_TRUE(std::isinf(fast));
        ++infinite;
        continue;
      }
      // Same graph, same integer costs: equal up to the float conversion.
      EXPECT_NEAR(fast, plan.path.cost_m, 1e-9) << r.transpose() << " -> " << t.transpose();
      ++compared;
    }
  }
  EXPECT_GT(compared, 100);
  // One field per target, however many robots asked; the planner only for starts not free.
  EXPECT_EQ(costs.fields_computed(), 3);
  EXPECT_LT(costs.planner_calls(), 3 * 60);
}

TEST(DispatchCostsTest, KeepsTheMostRecentFields) {
  const grid::OccupancyGrid map = testing_support::WalledRoom(60, 40);
  const planning::Costmap costmap(map);
  planning::AStarPlanner planner(costmap, nullptr);
  DispatchCostsOptions o;
  o.cached_targets = 2;
  DispatchCosts costs(costmap, planner, o);
  const Eigen::Vector2d r(1.0, 1.0), a(2.0, 1.0), b(2.0, 1.5), c(1.0, 1.5);
  costs.Cost(r, a);
  costs.Cost(r, b);
  costs.Cost(r, a);  // cached
  EXPECT_EQ(costs.fields_computed(), 2);
  costs.Cost(r, c);  // evicts b, the least recent
  costs.Cost(r, a);  // still cached
  EXPECT_EQ(costs.fields_computed(), 3);
  costs.Cost(r, b);
  EXPECT_EQ(costs.fields_computed(), 4);
  // A straight free line of 1 m costs at least 1 m (clearance costs only add).
  EXPECT_GE(costs.Cost(r, a), 1.0 - 1e-9);
}

}  // namespace
}  // namespace sonarfleet::server
