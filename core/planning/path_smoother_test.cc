// Shortcutting and gradient smoothing of A* paths: collision-free on the costmap, never
// longer than the raw path, end points kept, costs bounded, headings along the path.
#include "core/planning/path_smoother.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "core/planning/astar_planner.h"

#include "core/common/testing/test_grids.h"

namespace sonarfleet::planning {
namespace {

using testing_support::FreeGrid;

std::vector<Eigen::Vector2d> Points(const std::vector<geometry::Pose2>& poses) {
  std::vector<Eigen::Vector2d> p;
  for (const auto& q : poses) p.push_back(q.translation());
  return p;
}

void ExpectCollisionFree(const Costmap& costmap, const std::vector<Eigen::Vector2d>& p) {
  for (size_t i = 1; i < p.size(); ++i)
    ASSERT_TRUE(costmap.SegmentIsTraversable(p[i - 1], p[i])) << "segment " << i << ": " << p[i - 1].transpose()
                                                              << " -> " << p[i].transpose();
}

// An office-like map: outer walls, rooms with doors, pillars.
grid::OccupancyGrid OfficeLike(uint32_t seed) {
  const int w = 160, h = 120;
  grid::OccupancyGrid grid = FreeGrid(w, h);
  auto wall = [&](int x0, int y0, int x1, int y1) {
    for (int cy = y0; cy <= y1; ++cy)
      for (int cx = x0; cx <= x1; ++cx) grid.SetProbability(cx, cy, 0.99);
  };
  wall(0, 0, w - 1, 0);
  wall(0, h - 1, w - 1, h - 1);
  wall(0, 0, 0, h - 1);
  wall(w - 1, 0, w - 1, h - 1);
  std::mt19937 rng(seed);
  // Vertical walls at x = 40, 80, 120, each with a 20-cell door at a random height.
  for (int x : {40, 80, 120}) {
    const int door = 10 + static_cast<int>(rng() % (h - 40));
    wall(x, 0, x, door);
    wall(x, door + 20, x, h - 1);
  }
  for (int i = 0; i < 12; ++i) {
    const int cx = 5 + static_cast<int>(rng() % (w - 10)), cy = 5 + static_cast<int>(rng() % (h - 10));
    wall(cx, cy, cx + 2, cy + 2);
  }
  return grid;
}

TEST(PathSmootherTest, ShortcutsStraightenAStarPathsWithoutCuttingCorners) {
  int checked = 0;
  for (uint32_t seed = 1; seed <= 5; ++seed) {
    const Costmap costmap(OfficeLike(seed));
    AStarPlanner planner(costmap, nullptr);
    std::mt19937 rng(seed);
    for (int q = 0; q < 10; ++q) {
      const Eigen::Vector2d s(0.2 + 1.6 * (rng() % 1000) / 1000.0, 0.3 + 5.4 * (rng() % 1000) / 1000.0);
      const Eigen::Vector2d g(6.2 + 1.6 * (rng() % 1000) / 1000.0, 0.3 + 5.4 * (rng() % 1000) / 1000.0);
      const PlanResult r = planner.Plan(s, g);
      if (!r.ok()) continue;
      const std::vector<Eigen::Vector2d>& raw = r.path.points_m;
      ExpectCollisionFree(costmap, raw);  // A*'s own segments
      const double raw_cost = PolylineCost(costmap, raw);
      for (const bool smooth : {false, true}) {
        PathSmootherOptions options;
        options.smooth = smooth;
        const SmoothedPath out = SmoothPath(costmap, raw, options);
        const std::vector<Eigen::Vector2d> p = Points(out.poses);
        ASSERT_GE(p.size(), 2u);
        EXPECT_TRUE(p.front().isApprox(raw.front()));
        EXPECT_TRUE(p.back().isApprox(raw.back()));
        ExpectCollisionFree(costmap, p);
        EXPECT_LE(out.length_m, r.path.length_m + 1e-9);
        EXPECT_NEAR(out.length_m, PolylineLength(p), 1e-9);
        EXPECT_NEAR(out.cost_m, PolylineCost(costmap, p), 1e-9);
        // A shortcut costs at most 5 % more than what it replaces; smoothing at most 5 %
        // more than the shortcut path.
        EXPECT_LE(out.cost_m, 1.05 * 1.05 * raw_cost);
        // Every pose heads along the path: towards the next point, away from the last.
        for (size_t i = 0; i + 1 < p.size(); ++i) {
          const Eigen::Vector2d forward(std::cos(out.poses[i].theta), std::sin(out.poses[i].theta));
          EXPECT_GT(forward.dot(p[i + 1] - p[i]), 0.0) << i;
        }
      }
      // Shortcutting removes the grid's zig-zag: far fewer vertices, visibly shorter.
      const std::vector<Eigen::Vector2d> shortcut = ShortcutPath(costmap, raw, 0.05);
      EXPECT_LT(shortcut.size() * 5, raw.size());
      EXPECT_LT(PolylineLength(shortcut), 0.99 * r.path.length_m);
      ++checked;
    }
  }
  EXPECT_GT(checked, 30);
}

TEST(PathSmootherTest, OpenSpaceShortcutIsTheStraightLine) {
  const Costmap costmap(FreeGrid(60, 40));  // no obstacle, zero cost
  AStarPlanner planner(costmap, nullptr);
  const PlanResult r = planner.Plan({0.12, 0.13}, {2.87, 1.61});
  ASSERT_TRUE(r.ok());
  const std::vector<Eigen::Vector2d> s = ShortcutPath(costmap, r.path.points_m, 0.0);
  ASSERT_EQ(s.size(), 2u);
  EXPECT_NEAR(PolylineLength(s), (r.path.points_m.back() - r.path.points_m.front()).norm(), 1e-12);
  // Smoothing a straight line leaves it straight (all Laplacians are zero).
  const SmoothedPath out = SmoothPath(costmap, r.path.points_m);
  EXPECT_NEAR(out.length_m, PolylineLength(s), 1e-9);
  const double heading = std::atan2(s[1].y() - s[0].y(), s[1].x() - s[0].x());
  for (const auto& p : out.poses) EXPECT_NEAR(p.theta, heading, 1e-9);
}

TEST(PathSmootherTest, NoCostIncreaseAllowedKeepsTheShortcutCheaperThanTheRawPath) {
  // A corridor along a wall: a cut-off nearer the wall would be shorter but costlier.
  grid::OccupancyGrid grid = FreeGrid(140, 50);
  for (int cx = 0; cx < 140; ++cx) grid.SetProbability(cx, 0, 0.99);
  for (int cx = 40; cx < 100; ++cx)
    for (int cy = 0; cy < 12; ++cy) grid.SetProbability(cx, cy, 0.99);  // a bulge into the corridor
  const Costmap costmap(grid);
  AStarPlanner planner(costmap, nullptr);
  const PlanResult r = planner.Plan({0.5, 0.4}, {6.5, 0.4});
  ASSERT_TRUE(r.ok()) << r.reason;
  const double raw_cost = PolylineCost(costmap, r.path.points_m);
  const std::vector<Eigen::Vector2d> strict = ShortcutPath(costmap, r.path.points_m, 0.0);
  EXPECT_LE(PolylineCost(costmap, strict), raw_cost + 1e-9);
  ExpectCollisionFree(costmap, strict);
  const std::vector<Eigen::Vector2d> loose = ShortcutPath(costmap, r.path.points_m, 0.5);
  EXPECT_LE(PolylineLength(loose), PolylineLength(strict) + 1e-9);
  EXPECT_LE(PolylineCost(costmap, loose), 1.5 * raw_cost);
}

TEST(PathSmootherTest, SmoothingMovesThePathAwayFromWalls) {
  // A grid path zig-zagging along a wall 0.25-0.30 m away (just outside the inscribed
  // radius): smoothing with a desired clearance of 0.5 m pushes its interior away from the
  // wall. (A straight raw path could not move: any bulge would make it longer than the raw
  // path; the zig-zag, like A*'s, leaves room.)
  grid::OccupancyGrid grid = FreeGrid(120, 40);
  for (int cx = 0; cx < 120; ++cx) grid.SetProbability(cx, 0, 0.99);
  const Costmap costmap(grid);
  std::vector<Eigen::Vector2d> hugging;
  for (int cx = 5; cx <= 115; ++cx) hugging.push_back(costmap.geometry().CellCenter(cx, 5 + cx % 2));
  ExpectCollisionFree(costmap, hugging);
  PathSmootherOptions options;
  options.shortcut = false;
  options.iterations = 200;
  const SmoothedPath out = SmoothPath(costmap, hugging, options);
  const std::vector<Eigen::Vector2d> p = Points(out.poses);
  ExpectCollisionFree(costmap, p);
  const double before = costmap.Clearance(hugging[hugging.size() / 2]);
  const double after = costmap.Clearance(p[p.size() / 2]);
  EXPECT_NEAR(before, 0.25, 0.05 + 1e-6);
  EXPECT_GT(after, before + 0.05);
  // Pushing the middle away lengthens the path a little, but it stays no longer than the raw one.
  EXPECT_LE(out.length_m, PolylineLength(hugging) + 1e-9);
  EXPECT_LT(out.cost_m, PolylineCost(costmap, hugging));
}

TEST(PathSmootherTest, NeverLongerThanTheRawPathEvenWhenClearanceWantsABulge) {
  // A straight raw path 0.25 m from a wall: the clearance term pushes its middle away,
  // which would lengthen it; the smoother falls back to the (shortcut) raw path instead.
  grid::OccupancyGrid grid = FreeGrid(120, 40);
  for (int cx = 0; cx < 120; ++cx) grid.SetProbability(cx, 0, 0.99);
  const Costmap costmap(grid);
  std::vector<Eigen::Vector2d> straight;
  for (int cx = 5; cx <= 115; ++cx) straight.push_back(costmap.geometry().CellCenter(cx, 5));
  PathSmootherOptions options;
  options.shortcut = false;
  options.iterations = 200;
  const SmoothedPath out = SmoothPath(costmap, straight, options);
  EXPECT_LE(out.length_m, PolylineLength(straight) + 1e-9);
  ExpectCollisionFree(costmap, Points(out.poses));
}

TEST(PathSmootherTest, DegeneratePaths) {
  const Costmap costmap(FreeGrid(10, 10));
  EXPECT_TRUE(SmoothPath(costmap, {}).poses.empty());
  const SmoothedPath one = SmoothPath(costmap, {{0.2, 0.2}});
  ASSERT_EQ(one.poses.size(), 1u);
  EXPECT_EQ(one.length_m, 0.0);
  const SmoothedPath two = SmoothPath(costmap, {{0.1, 0.1}, {0.1, 0.4}});
  ASSERT_GE(two.poses.size(), 2u);
  EXPECT_NEAR(two.poses.front().theta, M_PI / 2, 1e-12);
  EXPECT_NEAR(two.length_m, 0.3, 1e-12);
}

}  // namespace
}  // namespace sonarfleet::planning
