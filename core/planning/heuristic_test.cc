// Dijkstra against octile distances and an independent Bellman-Ford; the ALT bound is
// admissible and consistent on random maps; landmark placement and tiny maps.
#include "core/planning/heuristic.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <random>
#include <vector>

#include "core/common/testing/test_grids.h"

namespace sonarfleet::planning {
namespace {

using testing_support::FreeGrid;

// Random blobs of obstacles; a small robot so that the map stays mostly connected.
Costmap RandomCostmap(uint32_t seed, int w, int h) {
  grid::OccupancyGrid grid = FreeGrid(w, h);
  std::mt19937 rng(seed);
  for (int i = 0; i < w * h / 60; ++i) {
    const int cx = static_cast<int>(rng() % w), cy = static_cast<int>(rng() % h);
    const int len = 1 + static_cast<int>(rng() % 6);
    const bool horizontal = rng() % 2;
    for (int k = 0; k < len; ++k) {
      const int x = horizontal ? cx + k : cx, y = horizontal ? cy : cy + k;
      if (x < w && y < h) grid.SetProbability(x, y, 0.99);
    }
  }
  CostmapOptions options;
  options.robot_radius_m = 0.04;
  options.safety_margin_m = 0.01;
  options.inflation_radius_m = 0.4;
  return Costmap(grid, options);
}

// Independent reference: Bellman-Ford relaxation over Costmap::MoveCost until nothing changes.
std::vector<CostUnits> BellmanFord(const Costmap& costmap, int source) {
  std::vector<uint64_t> d(static_cast<size_t>(costmap.num_nodes()), ~uint64_t{0});
  d[source] = 0;
  for (bool changed = true; changed;) {
    changed = false;
    for (int n = 0; n < costmap.num_nodes(); ++n) {
      if (d[n] == ~uint64_t{0} || costmap.NodeUnits(n) == 0) continue;
      for (int m = 0; m < Costmap::kNumMoves; ++m) {
        const CostUnits c = costmap.MoveCost(n, m);
        if (c == kUnreachable) continue;
        const int to = n + costmap.MoveOffset(m);
        if (d[n] + c < d[to]) {
          d[to] = d[n] + c;
          changed = true;
        }
      }
    }
  }
  std::vector<CostUnits> out(d.size());
  for (size_t i = 0; i < d.size(); ++i) out[i] = d[i] == ~uint64_t{0} ? kUnreachable : static_cast<CostUnits>(d[i]);
  return out;
}

TEST(ComputeCostFromTest, OpenGridCostsAreOctile) {
  const Costmap costmap(FreeGrid(23, 17));  // no obstacle: zero clearance cost everywhere
  std::vector<CostUnits> cost;
  std::vector<uint8_t> parent;
  const int source = costmap.Node(4, 9);
  ComputeCostFrom(costmap, source, &cost, &parent);
  for (int cy = 0; cy < 17; ++cy)
    for (int cx = 0; cx < 23; ++cx) EXPECT_EQ(cost[costmap.Node(cx, cy)], Costmap::OctileCost(cx - 4, cy - 9));
  EXPECT_EQ(parent[source], 0xFF);
  // Walking the parents back reaches the source with exactly the reported cost.
  int node = costmap.Node(20, 1);
  CostUnits total = 0;
  while (node != source) {
    const int prev = node - costmap.MoveOffset(parent[node]);
    total += costmap.MoveCost(prev, parent[node]);
    node = prev;
  }
  EXPECT_EQ(total, cost[costmap.Node(20, 1)]);
  // Padding and an invalid source.
  EXPECT_EQ(cost[0], kUnreachable);
  ComputeCostFrom(costmap, 0, &cost);
  EXPECT_TRUE(std::all_of(cost.begin(), cost.end(), [](CostUnits c) { return c == kUnreachable; }));
}

int FirstTraversable(const Costmap& costmap) {
  for (int n = 0; n < costmap.num_nodes(); ++n)
    if (costmap.NodeUnits(n) != 0) return n;
  return -1;
}

TEST(ComputeCostFromTest, MatchesBellmanFordOnRandomMaps) {
  for (uint32_t seed = 1; seed <= 3; ++seed) {
    const Costmap costmap = RandomCostmap(seed, 40, 30);
    const int source = FirstTraversable(costmap);
    std::vector<CostUnits> cost;
    ComputeCostFrom(costmap, source, &cost);
    EXPECT_EQ(cost, BellmanFord(costmap, source)) << "seed " << seed;
  }
}

// Stopped at max_cost: every node within it is exact, the search left some farther ones.
TEST(ComputeCostFromTest, StopsAtMaxCostWithExactCostsWithin) {
  for (uint32_t seed = 1; seed <= 3; ++seed) {
    const Costmap costmap = RandomCostmap(seed, 40, 30);
    const int source = FirstTraversable(costmap);
    std::vector<CostUnits> full, bounded;
    ComputeCostFrom(costmap, source, &full);
    const CostUnits max_cost = 15 * Costmap::kUnitsPerCell;
    ComputeCostFrom(costmap, source, &bounded, nullptr, max_cost);
    int within = 0, left = 0;
    for (size_t n = 0; n < full.size(); ++n) {
      if (full[n] <= max_cost) {
        EXPECT_EQ(bounded[n], full[n]) << "seed " << seed << " node " << n;
        ++within;
      } else {
        EXPECT_GT(bounded[n], max_cost) << "seed " << seed << " node " << n;
        left += full[n] != kUnreachable && bounded[n] == kUnreachable;
      }
    }
    EXPECT_GT(within, 20) << "seed " << seed;
    EXPECT_GT(left, 100) << "seed " << seed;
  }
}

TEST(LandmarkHeuristicTest, BoundIsAdmissibleAndConsistentOnRandomMaps) {
  for (uint32_t seed = 1; seed <= 4; ++seed) {
    const Costmap costmap = RandomCostmap(seed, 60, 45);
    LandmarkOptions options;
    options.num_landmarks = 6;
    const LandmarkHeuristic alt(costmap, options);
    ASSERT_EQ(alt.num_landmarks(), 6);
    std::mt19937 rng(seed);
    std::vector<int> free_nodes;
    for (int n = 0; n < costmap.num_nodes(); ++n)
      if (costmap.NodeUnits(n) != 0) free_nodes.push_back(n);
    int tight = 0, checked = 0;
    for (int q = 0; q < 12; ++q) {
      const int goal = free_nodes[rng() % free_nodes.size()];
      std::vector<CostUnits> to_goal;
      ComputeCostFrom(costmap, goal, &to_goal);  // undirected: cost to the goal = cost from it
      for (int n : free_nodes) {
        const CostUnits h = alt.LowerBound(n, goal);
        EXPECT_EQ(h, alt.LowerBound(goal, n));
        if (to_goal[n] == kUnreachable) continue;
        ++checked;
        ASSERT_LE(h, to_goal[n]) << "seed " << seed << " node " << n;  // admissible
        if (h == to_goal[n]) ++tight;
        for (int m = 0; m < Costmap::kNumMoves; ++m) {  // consistent: h(n) <= c(n, m) + h(m)
          const CostUnits c = costmap.MoveCost(n, m);
          if (c == kUnreachable) continue;
          ASSERT_LE(h, static_cast<uint64_t>(c) + alt.LowerBound(n + costmap.MoveOffset(m), goal));
        }
      }
      EXPECT_EQ(alt.LowerBound(goal, goal), 0u);
    }
    // Not a trivial bound: exact for a good share of the nodes.
    EXPECT_GT(tight, checked / 20) << "seed " << seed;
  }
}

TEST(LandmarkHeuristicTest, LandmarksAreDistinctFarApartFreeNodes) {
  const Costmap costmap(FreeGrid(50, 30));
  LandmarkOptions options;
  options.num_landmarks = 4;
  const LandmarkHeuristic alt(costmap, options);
  ASSERT_EQ(alt.num_landmarks(), 4);
  std::vector<Eigen::Vector2i> cells;
  for (int l : alt.landmark_nodes()) {
    EXPECT_NE(costmap.NodeUnits(l), 0);
    cells.push_back(costmap.NodeCell(l));
  }
  // Farthest-point selection on an empty rectangle: first the corner farthest from the
  // first cell (0, 0), then (0, 0) itself; after that each landmark is the node farthest
  // (octile) from the ones before, so those distances never increase.
  EXPECT_EQ(cells[0], Eigen::Vector2i(49, 29));
  EXPECT_EQ(cells[1], Eigen::Vector2i(0, 0));
  CostUnits previous = kUnreachable;
  for (size_t i = 1; i < cells.size(); ++i) {
    CostUnits nearest = kUnreachable;
    for (size_t j = 0; j < i; ++j) {
      EXPECT_NE(cells[i], cells[j]);
      nearest = std::min(nearest, Costmap::OctileCost(cells[i].x() - cells[j].x(), cells[i].y() - cells[j].y()));
    }
    EXPECT_LE(nearest, previous);
    // ...and no node is farther from the landmarks before it.
    for (int cy = 0; cy < 30; ++cy)
      for (int cx = 0; cx < 50; ++cx) {
        CostUnits d = kUnreachable;
        for (size_t j = 0; j < i; ++j)
          d = std::min(d, Costmap::OctileCost(cx - cells[j].x(), cy - cells[j].y()));
        ASSERT_LE(d, nearest);
      }
    previous = nearest;
  }
  // On an empty map the bound between any two nodes is exact (octile).
  EXPECT_EQ(alt.LowerBound(costmap.Node(3, 4), costmap.Node(40, 20)), Costmap::OctileCost(37, 16));
  EXPECT_GE(alt.memory_bytes(), static_cast<size_t>(costmap.num_traversable()) * 4 * sizeof(CostUnits));
  EXPECT_EQ(alt.Row(0), nullptr);  // padding
}

TEST(LandmarkHeuristicTest, TinyMapsGetFewerLandmarksAndSmallComponentsNone) {
  // Three free cells in a row, the rest occupied, plus a 2-cell island.
  grid::OccupancyGrid grid = FreeGrid(8, 3);
  for (int cy = 0; cy < 3; ++cy)
    for (int cx = 0; cx < 8; ++cx)
      if (!(cy == 1 && (cx <= 2 || cx >= 6))) grid.SetProbability(cx, cy, 0.99);
  CostmapOptions options;
  options.robot_radius_m = 0.0;
  options.safety_margin_m = 0.0;
  options.cost_scale = 0.0;
  const Costmap costmap(grid, options);
  ASSERT_EQ(costmap.num_components(), 2);
  LandmarkOptions lopt;
  lopt.num_landmarks = 16;
  lopt.min_component_fraction = 0.5;  // the island (2 of 5 cells) gets no landmark
  const LandmarkHeuristic alt(costmap, lopt);
  EXPECT_EQ(alt.num_landmarks(), 3);
  EXPECT_EQ(alt.LowerBound(costmap.Node(0, 1), costmap.Node(2, 1)), 2 * 256u);
  // The island: no landmark reaches it, so no information (0), never an overestimate.
  EXPECT_EQ(alt.LowerBound(costmap.Node(6, 1), costmap.Node(7, 1)), 0u);
  lopt.num_landmarks = 0;
  EXPECT_EQ(LandmarkHeuristic(costmap, lopt).num_landmarks(), 0);
}

}  // namespace
}  // namespace sonarfleet::planning
