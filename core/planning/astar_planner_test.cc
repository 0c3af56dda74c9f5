// A* on hand-made grids with known optimal costs; ALT and octile A* return exactly
// Dijkstra's cost on random maps and on the office map; every failure type; start
// escape and goal tolerance; determinism with reused buffers.
#include "core/planning/astar_planner.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "core/io/map_io.h"

#include "core/common/testing/test_grids.h"

namespace sonarfleet::planning {
namespace {

using testing_support::FreeGrid;

// Only lethal cells block, no clearance cost: pure 8-connected geometry.
CostmapOptions PointRobot() {
  CostmapOptions o;
  o.robot_radius_m = 0.0;
  o.safety_margin_m = 0.0;
  o.cost_scale = 0.0;
  return o;
}

Eigen::Vector2d Center(const Costmap& c, int cx, int cy) { return c.geometry().CellCenter(cx, cy); }

AStarOptions WithHeuristic(HeuristicKind kind) {
  AStarOptions o;
  o.heuristic = kind;
  return o;
}

// The path is 8-connected through free cells, without corner cutting, and its move costs
// add up to the reported cost.
void ExpectValidPath(const Costmap& costmap, const GridPath& path) {
  ASSERT_FALSE(path.cells.empty());
  ASSERT_EQ(path.cells.size(), path.points_m.size());
  uint64_t cost = 0;
  double length = 0;
  for (size_t i = 0; i < path.cells.size(); ++i) {
    const Eigen::Vector2i c = path.cells[i];
    ASSERT_TRUE(costmap.IsTraversable(c.x(), c.y())) << c.transpose();
    EXPECT_TRUE(path.points_m[i].isApprox(Center(costmap, c.x(), c.y())));
    if (i == 0) continue;
    const Eigen::Vector2i d = c - path.cells[i - 1];
    int move = -1;
    for (int m = 0; m < Costmap::kNumMoves; ++m)
      if (Costmap::kMoveDx[m] == d.x() && Costmap::kMoveDy[m] == d.y()) move = m;
    ASSERT_GE(move, 0) << "not 8-connected at " << i;
    const CostUnits step = costmap.MoveCost(costmap.Node(path.cells[i - 1].x(), path.cells[i - 1].y()), move);
    ASSERT_NE(step, kUnreachable) << "forbidden move at " << i;
    cost += step;
    length += (path.points_m[i] - path.points_m[i - 1]).norm();
  }
  EXPECT_EQ(cost, path.cost_units);
  EXPECT_NEAR(length, path.length_m, 1e-9);
  EXPECT_NEAR(path.cost_m, costmap.UnitsToMeters(static_cast<double>(path.cost_units)), 1e-12);
}

TEST(AStarPlannerTest, OpenGridCostIsOctileDistance) {
  const Costmap costmap(FreeGrid(30, 20), PointRobot());
  for (HeuristicKind kind : {HeuristicKind::kNone, HeuristicKind::kOctile, HeuristicKind::kLandmarks}) {
    const LandmarkHeuristic alt(costmap);
    AStarPlanner planner(costmap, &alt, WithHeuristic(kind));
    const PlanResult r = planner.Plan(Center(costmap, 2, 3), Center(costmap, 25, 13));
    ASSERT_TRUE(r.ok()) << r.reason;
    EXPECT_EQ(r.path.cost_units, 13 * 256u + 10 * 362u);
    EXPECT_NEAR(r.path.length_m, 0.05 * (13 + 10 * std::sqrt(2.0)), 1e-9);
    EXPECT_EQ(r.path.cells.size(), 24u);  // 23 moves
    ExpectValidPath(costmap, r.path);
  }
}

TEST(AStarPlannerTest, WallDetourHasTheHandComputedCost) {
  // 20 x 10 cells, a wall at x = 10 for y = 0..7. From (5, 0) to (15, 0): up to (9, 8)
  // (octile 4 diagonal + 4 straight), across (9, 8) -> (10, 8) -> (11, 8) (the corner rule
  // forbids (9, 7) -> (10, 8)), down to (15, 0) (octile again).
  grid::OccupancyGrid grid = FreeGrid(20, 10);
  for (int cy = 0; cy <= 7; ++cy) grid.SetProbability(10, cy, 0.99);
  const Costmap costmap(grid, PointRobot());
  const CostUnits want = 2 * (4 * 362u + 4 * 256u) + 2 * 256u;
  const LandmarkHeuristic alt(costmap);
  for (HeuristicKind kind : {HeuristicKind::kNone, HeuristicKind::kOctile, HeuristicKind::kLandmarks}) {
    AStarPlanner planner(costmap, &alt, WithHeuristic(kind));
    const PlanResult r = planner.Plan(Center(costmap, 5, 0), Center(costmap, 15, 0));
    ASSERT_TRUE(r.ok()) << r.reason;
    EXPECT_EQ(r.path.cost_units, want);
    ExpectValidPath(costmap, r.path);
  }
}

TEST(AStarPlannerTest, ClearanceCostPullsThePathOffTheWall) {
  // A 2 m wide corridor; start and goal 0.30 m from the lower wall. The cheapest path
  // rises away from the wall, so it is longer than the straight line but costs less than
  // the straight line would.
  grid::OccupancyGrid grid = FreeGrid(120, 42);
  for (int cx = 0; cx < 120; ++cx) {
    grid.SetProbability(cx, 0, 0.99);
    grid.SetProbability(cx, 41, 0.99);
  }
  const Costmap costmap(grid);  // default options: cost_scale 3 at 0.22 m, zero from 0.6 m
  const LandmarkHeuristic alt(costmap);
  AStarPlanner planner(costmap, &alt);
  const PlanResult r = planner.Plan(Center(costmap, 5, 6), Center(costmap, 114, 6));
  ASSERT_TRUE(r.ok()) << r.reason;
  ExpectValidPath(costmap, r.path);
  int max_y = 0;
  for (const auto& c : r.path.cells) max_y = std::max(max_y, c.y());
  EXPECT_GE(max_y, 12);  // 0.6 m from the wall: zero clearance cost
  CostUnits straight = 0;
  for (int cx = 5; cx < 114; ++cx) straight += Costmap::StraightCost(costmap.NodeUnits(costmap.Node(cx, 6)), costmap.NodeUnits(costmap.Node(cx + 1, 6)));
  EXPECT_LT(r.path.cost_units, straight);
  EXPECT_GT(r.path.length_m, 109 * 0.05);
}

// Random maps: every heuristic gives exactly Dijkstra's cost (admissibility), on the
// same or a different optimal path.
TEST(AStarPlannerTest, AllHeuristicsReturnDijkstraCostOnRandomMaps) {
  int compared = 0;
  for (uint32_t seed = 1; seed <= 6; ++seed) {
    grid::OccupancyGrid grid = FreeGrid(90, 70);
    std::mt19937 rng(seed);
    for (int i = 0; i < 110; ++i) {
      const int cx = static_cast<int>(rng() % 90), cy = static_cast<int>(rng() % 70);
      const int len = 2 + static_cast<int>(rng() % 14);
      const bool horizontal = rng() % 2;
      for (int k = 0; k < len; ++k) {
        const int x = horizontal ? cx + k : cx, y = horizontal ? cy : cy + k;
        if (x < 90 && y < 70) grid.SetProbability(x, y, 0.99);
      }
    }
    CostmapOptions options;
    options.robot_radius_m = 0.05;
    options.safety_margin_m = 0.0;
    options.inflation_radius_m = 0.4;
    const Costmap costmap(grid, options);
    LandmarkOptions lopt;
    lopt.num_landmarks = 8;
    const LandmarkHeuristic alt(costmap, lopt);
    AStarPlanner dijkstra(costmap, &alt, WithHeuristic(HeuristicKind::kNone));
    AStarPlanner octile(costmap, &alt, WithHeuristic(HeuristicKind::kOctile));
    AStarPlanner landmarks(costmap, &alt, WithHeuristic(HeuristicKind::kLandmarks));
    AStarOptions active_options;
    active_options.max_active_landmarks = 3;
    AStarPlanner active(costmap, &alt, active_options);
    std::vector<Eigen::Vector2i> free_cells;
    for (int cy = 0; cy < 70; ++cy)
      for (int cx = 0; cx < 90; ++cx)
        if (costmap.IsTraversable(cx, cy)) free_cells.emplace_back(cx, cy);
    for (int q = 0; q < 40; ++q) {
      const Eigen::Vector2i s = free_cells[rng() % free_cells.size()], g = free_cells[rng() % free_cells.size()];
      const PlanResult rd = dijkstra.Plan(Center(costmap, s.x(), s.y()), Center(costmap, g.x(), g.y()));
      const PlanResult ro = octile.Plan(Center(costmap, s.x(), s.y()), Center(costmap, g.x(), g.y()));
      const PlanResult rl = landmarks.Plan(Center(costmap, s.x(), s.y()), Center(costmap, g.x(), g.y()));
      const PlanResult ra = active.Plan(Center(costmap, s.x(), s.y()), Center(costmap, g.x(), g.y()));
      const bool connected = costmap.Component(costmap.Node(s.x(), s.y())) == costmap.Component(costmap.Node(g.x(), g.y()));
      ASSERT_EQ(rd.ok(), connected);
      ASSERT_EQ(ro.ok(), connected);
      ASSERT_EQ(rl.ok(), connected);
      ASSERT_EQ(ra.ok(), connected);
      if (!connected) {
        EXPECT_EQ(rl.error, PlanError::kNoPath);
        continue;
      }
      // Independent reference: a full Dijkstra from the start.
      std::vector<CostUnits> cost;
      ComputeCostFrom(costmap, costmap.Node(s.x(), s.y()), &cost);
      const CostUnits want = cost[costmap.Node(g.x(), g.y())];
      ASSERT_EQ(rd.path.cost_units, want) << "seed " << seed << " query " << q;
      ASSERT_EQ(ro.path.cost_units, want) << "seed " << seed << " query " << q;
      ASSERT_EQ(rl.path.cost_units, want) << "seed " << seed << " query " << q;
      ASSERT_EQ(ra.path.cost_units, want) << "seed " << seed << " query " << q;
      ExpectValidPath(costmap, rl.path);
      // Better heuristics expand no more nodes than weaker ones (here: ALT >= octile).
      EXPECT_LE(rl.stats.expanded, rd.stats.expanded);
      EXPECT_LE(ro.stats.expanded, rd.stats.expanded);
      ++compared;
    }
  }
  EXPECT_GT(compared, 150);
}

TEST(AStarPlannerTest, LandmarksOnTheOfficeMapAreExactAndExpandLess) {
  auto map = io::LoadRosMap(std::string(SONARFLEET_SOURCE_DIR) + "/maps/office.yaml");
  ASSERT_TRUE(map.ok()) << map.error();
  const Costmap costmap(map->grid);
  LandmarkOptions lopt;
  lopt.num_landmarks = 6;
  const LandmarkHeuristic alt(costmap, lopt);
  AStarPlanner dijkstra(costmap, &alt, WithHeuristic(HeuristicKind::kNone));
  AStarPlanner octile(costmap, &alt, WithHeuristic(HeuristicKind::kOctile));
  AStarPlanner landmarks(costmap, &alt);
  // Robot start poses of maps/office.world.yaml: corridors and offices.
  const std::vector<Eigen::Vector2d> points = {{10.0, 6.25}, {25.0, 6.25}, {6.25, 15.0}, {33.75, 27.0},
                                               {20.0, 33.75}, {14.0, 20.0}, {7.6, 2.5}};
  int64_t expanded_alt = 0, expanded_octile = 0;
  for (size_t i = 0; i < points.size(); ++i) {
    const Eigen::Vector2d& s = points[i];
    const Eigen::Vector2d& g = points[(i + 3) % points.size()];
    const PlanResult rd = dijkstra.Plan(s, g), ro = octile.Plan(s, g), rl = landmarks.Plan(s, g);
    ASSERT_TRUE(rd.ok() && ro.ok() && rl.ok()) << rd.reason << ro.reason << rl.reason;
    EXPECT_EQ(rl.path.cost_units, rd.path.cost_units);
    EXPECT_EQ(ro.path.cost_units, rd.path.cost_units);
    ExpectValidPath(costmap, rl.path);
    expanded_alt += rl.stats.expanded;
    expanded_octile += ro.stats.expanded;
  }
  EXPECT_LT(2 * expanded_alt, expanded_octile);
}

class FailureTest : public ::testing::Test {
 protected:
  // Two rooms (x < 40 and x > 40) split by a wall at x = 40; an occupied block in the left
  // room at (10..14, 10..14); an unknown cell at (30, 30).
  FailureTest() : grid_(FreeGrid(80, 40)) {
    for (int cy = 0; cy < 40; ++cy) grid_.SetProbability(40, cy, 0.99);
    for (int cy = 10; cy < 15; ++cy)
      for (int cx = 10; cx < 15; ++cx) grid_.SetProbability(cx, cy, 0.99);
    grid_.SetLogOdds(30, 30, 0.f);
    costmap_ = Costmap(grid_);
    alt_ = LandmarkHeuristic(costmap_);
  }
  PlanResult Plan(const Eigen::Vector2d& s, const Eigen::Vector2d& g, const AStarOptions& o = {}) {
    AStarPlanner planner(costmap_, &alt_, o);
    return planner.Plan(s, g);
  }
  Eigen::Vector2d C(int cx, int cy) const { return Center(costmap_, cx, cy); }

  grid::OccupancyGrid grid_;
  Costmap costmap_;
  LandmarkHeuristic alt_;
};

TEST_F(FailureTest, EachFailureHasItsTypeAndAReason) {
  const Eigen::Vector2d ok_start = C(5, 30), ok_goal = C(30, 5);
  ASSERT_TRUE(Plan(ok_start, ok_goal).ok());
  struct Case {
    Eigen::Vector2d start, goal;
    PlanError error;
  };
  const double nan = std::nan("");
  const std::vector<Case> cases = {
      {{nan, 1.0}, ok_goal, PlanError::kInvalidInput},
      {ok_start, {1.0, INFINITY}, PlanError::kInvalidInput},
      {{-0.01, 1.0}, ok_goal, PlanError::kStartOutsideMap},
      {{4.0, 1.0}, ok_goal, PlanError::kStartOutsideMap},  // x = 4.0 m is cell 80: just outside
      {ok_start, {1.0, 2.0}, PlanError::kGoalOutsideMap},
      {C(12, 12), ok_goal, PlanError::kStartInObstacle},   // occupied
      {C(30, 30), ok_goal, PlanError::kStartInObstacle},   // unknown = lethal by default
      {ok_start, C(12, 12), PlanError::kGoalInObstacle},   // occupied
      {ok_start, C(12, 17), PlanError::kGoalInObstacle},   // 0.15 m from the block: inscribed
      {ok_start, C(60, 20), PlanError::kNoPath},           // the other room
  };
  for (size_t i = 0; i < cases.size(); ++i) {
    const PlanResult r = Plan(cases[i].start, cases[i].goal);
    ASSERT_FALSE(r.ok()) << "case " << i;
    EXPECT_EQ(*r.error, cases[i].error) << "case " << i << ": " << r.reason;
    EXPECT_FALSE(r.reason.empty());
    EXPECT_STRNE(PlanErrorName(*r.error), "unknown");
  }
  // A start deep in the inscribed zone, beyond the escape radius: 0.05 m from the block
  // (the nearest free cell, 0.25 m from the block, is 0.20 m away).
  AStarOptions small_escape;
  small_escape.start_escape_radius_m = 0.1;
  const PlanResult deep = Plan(C(12, 15), ok_goal, small_escape);
  ASSERT_FALSE(deep.ok());
  EXPECT_EQ(*deep.error, PlanError::kStartInObstacle);
  EXPECT_NE(deep.reason.find("inscribed"), std::string::npos) << deep.reason;
}

TEST_F(FailureTest, StartInTheInscribedZoneEscapesToTheNearestFreeCell) {
  // 0.15 m above the block's top row (y = 14): inscribed (0.22 m); the nearest free cells
  // are 0.25 m from the block, one cell further up.
  const Eigen::Vector2d start = C(12, 17);
  ASSERT_EQ(costmap_.Class(12, 17), CellClass::kInscribed);
  const PlanResult r = Plan(start, C(30, 5));
  ASSERT_TRUE(r.ok()) << r.reason;
  EXPECT_TRUE(r.path.start_escaped);
  EXPECT_FALSE(r.path.goal_moved);
  EXPECT_EQ(r.path.cells.front(), Eigen::Vector2i(12, 19));
  EXPECT_LE((r.path.points_m.front() - start).norm(), AStarOptions().start_escape_radius_m);
  ExpectValidPath(costmap_, r.path);
}

TEST_F(FailureTest, GoalToleranceMovesABlockedOrUnreachableGoal) {
  AStarOptions tolerant;
  tolerant.goal_tolerance_m = 0.3;
  // Inscribed goal: moved to the nearest free cell.
  const PlanResult a = Plan(C(5, 30), C(12, 17), tolerant);
  ASSERT_TRUE(a.ok()) << a.reason;
  EXPECT_TRUE(a.path.goal_moved);
  EXPECT_LE((a.path.points_m.back() - C(12, 17)).norm(), 0.3 + 1e-9);
  EXPECT_EQ(a.path.cells.back(), Eigen::Vector2i(12, 19));
  // Goal on the wall's far side: 0.3 m is not enough to get back into the start's room
  // (the free cells of the left room end 0.25 m before the wall: x <= 35, ...)
  const PlanResult b = Plan(C(5, 30), C(41, 20), tolerant);
  ASSERT_FALSE(b.ok());
  EXPECT_EQ(*b.error, PlanError::kGoalInObstacle);
  // ... but 0.5 m is; the moved goal is in the start's room.
  tolerant.goal_tolerance_m = 0.5;
  const PlanResult c = Plan(C(5, 30), C(41, 20), tolerant);
  ASSERT_TRUE(c.ok()) << c.reason;
  EXPECT_LT(c.path.cells.back().x(), 40);
  // Free goal in the other room, tolerance too small to reach this one: no path.
  EXPECT_EQ(*Plan(C(5, 30), C(60, 20), tolerant).error, PlanError::kNoPath);
}

TEST_F(FailureTest, StartEqualsGoal) {
  const PlanResult r = Plan(C(5, 30), C(5, 30) + Eigen::Vector2d(0.01, -0.01));
  ASSERT_TRUE(r.ok()) << r.reason;
  EXPECT_EQ(r.path.cells.size(), 1u);
  EXPECT_EQ(r.path.cost_units, 0u);
  EXPECT_EQ(r.path.length_m, 0.0);
}

TEST(AStarPlannerTest, DeterministicWithReusedBuffers) {
  grid::OccupancyGrid grid = FreeGrid(70, 50);
  std::mt19937 rng(11);
  for (int i = 0; i < 60; ++i) grid.SetProbability(static_cast<int>(rng() % 70), static_cast<int>(rng() % 50), 0.99);
  const Costmap costmap(grid, PointRobot());  // zero cost: many equal-cost paths, ties everywhere
  const LandmarkHeuristic alt(costmap);
  AStarPlanner reused(costmap, &alt);
  std::vector<std::pair<Eigen::Vector2d, Eigen::Vector2d>> queries;
  for (int q = 0; q < 30; ++q) {
    Eigen::Vector2i s, g;
    do s = {static_cast<int>(rng() % 70), static_cast<int>(rng() % 50)}; while (!costmap.IsTraversable(s.x(), s.y()));
    do g = {static_cast<int>(rng() % 70), static_cast<int>(rng() % 50)}; while (!costmap.IsTraversable(g.x(), g.y()));
    queries.emplace_back(Center(costmap, s.x(), s.y()), Center(costmap, g.x(), g.y()));
  }
  std::vector<PlanResult> first;
  for (const auto& [s, g] : queries) first.push_back(reused.Plan(s, g));
  // Again in reverse order on the same planner, and each on a fresh planner.
  for (size_t i = queries.size(); i-- > 0;) {
    const PlanResult again = reused.Plan(queries[i].first, queries[i].second);
    AStarPlanner fresh(costmap, &alt);
    const PlanResult other = fresh.Plan(queries[i].first, queries[i].second);
    ASSERT_EQ(again.ok(), first[i].ok());
    if (!again.ok()) continue;
    EXPECT_EQ(again.path.cells, first[i].path.cells) << "query " << i;
    EXPECT_EQ(other.path.cells, first[i].path.cells) << "query " << i;
    EXPECT_EQ(again.stats.expanded, first[i].stats.expanded);
  }
}

TEST(AStarPlannerTest, StaticMapLandmarksStayExactWithNewObstaclesMarked) {
  // Replanning around obstacles the map does not show: the table of the static map is a
  // valid (admissible, consistent) bound on the marked costmap, whose costs are only higher.
  grid::OccupancyGrid grid = FreeGrid(100, 80);
  std::mt19937 rng(5);
  for (int i = 0; i < 40; ++i) grid.SetProbability(static_cast<int>(rng() % 100), static_cast<int>(rng() % 80), 0.99);
  const Costmap static_map(grid);
  const LandmarkHeuristic alt(static_map);
  grid::OccupancyGrid marked = grid;
  for (int i = 0; i < 25; ++i) {  // new obstacles: 3 x 3 blocks
    const int cx = static_cast<int>(rng() % 97), cy = static_cast<int>(rng() % 77);
    for (int dy = 0; dy < 3; ++dy)
      for (int dx = 0; dx < 3; ++dx) marked.SetProbability(cx + dx, cy + dy, 0.99);
  }
  const Costmap now(marked);
  ASSERT_TRUE(alt.CompatibleWith(now));
  AStarPlanner with_table(now, &alt);
  AStarPlanner dijkstra(now, nullptr, WithHeuristic(HeuristicKind::kNone));
  int compared = 0;
  for (int q = 0; q < 60; ++q) {
    const Eigen::Vector2i s(static_cast<int>(rng() % 100), static_cast<int>(rng() % 80));
    const Eigen::Vector2i g(static_cast<int>(rng() % 100), static_cast<int>(rng() % 80));
    const PlanResult a = with_table.Plan(Center(now, s.x(), s.y()), Center(now, g.x(), g.y()));
    const PlanResult b = dijkstra.Plan(Center(now, s.x(), s.y()), Center(now, g.x(), g.y()));
    ASSERT_EQ(a.ok(), b.ok());
    if (!a.ok()) continue;
    EXPECT_EQ(a.path.cost_units, b.path.cost_units) << "query " << q;
    ExpectValidPath(now, a.path);
    ++compared;
  }
  EXPECT_GT(compared, 20);
  // A table for another grid size is not compatible.
  EXPECT_FALSE(alt.CompatibleWith(Costmap(FreeGrid(99, 80))));
}

TEST(AStarPlannerTest, LandmarkKindWithoutLandmarksFallsBackToOctile) {
  const Costmap costmap(FreeGrid(40, 30), PointRobot());
  AStarPlanner no_table(costmap, nullptr);
  AStarPlanner octile(costmap, nullptr, WithHeuristic(HeuristicKind::kOctile));
  const PlanResult a = no_table.Plan(Center(costmap, 1, 1), Center(costmap, 35, 20));
  const PlanResult b = octile.Plan(Center(costmap, 1, 1), Center(costmap, 35, 20));
  ASSERT_TRUE(a.ok() && b.ok());
  EXPECT_EQ(a.path.cells, b.path.cells);
  EXPECT_EQ(a.stats.expanded, b.stats.expanded);
}

}  // namespace
}  // namespace sonarfleet::planning
