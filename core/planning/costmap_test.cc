// Costmap classes and clearance costs against brute-force distances, unknown cells,
// integer move costs, connectivity, segment checks and the exact segment cost integral.
#include "core/planning/costmap.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include "core/common/testing/test_grids.h"

namespace sonarfleet::planning {
namespace {

using testing_support::FreeGrid;

void Occupy(grid::OccupancyGrid* grid, int cx, int cy) { grid->SetProbability(cx, cy, 0.99); }

TEST(CostmapTest, ClassesAndCostFollowTheDistanceToTheNearestObstacle) {
  grid::OccupancyGrid grid = FreeGrid(41, 41);
  Occupy(&grid, 20, 20);
  Occupy(&grid, 6, 33);
  CostmapOptions options;  // inscribed 0.22 m, scale 3, k = 10 1/m, cut at 0.6 m
  const Costmap costmap(grid, options);
  const double res = 0.05;
  int inscribed = 0, costly = 0, zero = 0;
  for (int cy = 0; cy < 41; ++cy) {
    for (int cx = 0; cx < 41; ++cx) {
      const double d = res * std::min(std::hypot(cx - 20, cy - 20), std::hypot(cx - 6, cy - 33));
      const CellClass c = costmap.Class(cx, cy);
      if (d == 0) {
        EXPECT_EQ(c, CellClass::kLethal);
      } else if (d <= 0.22 + 1e-6) {
        EXPECT_EQ(c, CellClass::kInscribed) << cx << "," << cy;
        EXPECT_TRUE(std::isinf(costmap.Cost(cx, cy)));
        EXPECT_EQ(costmap.NodeUnits(costmap.Node(cx, cy)), 0);
        ++inscribed;
      } else {
        ASSERT_EQ(c, CellClass::kFree) << cx << "," << cy;
        const double want = d >= 0.6 ? 0.0 : 3.0 * std::exp(-10.0 * (d - 0.22));
        // The distance transform is float: 1e-4 m of distance error is 1e-3 relative in cost.
        EXPECT_NEAR(costmap.Cost(cx, cy), want, 1e-3 * want + 1e-9) << cx << "," << cy;
        // Half-step units: round(128 (1 + cost)).
        EXPECT_NEAR(costmap.NodeUnits(costmap.Node(cx, cy)), 128.0 * (1.0 + want), 0.5 + 1e-3 * 128 * want);
        if (want > 0) ++costly; else ++zero;
      }
    }
  }
  // A disc of radius 4.4 cells around each obstacle, minus the obstacle: 60 cells each.
  EXPECT_EQ(inscribed, 2 * 60);
  EXPECT_GT(costly, 100);
  EXPECT_GT(zero, 100);
  EXPECT_EQ(costmap.num_traversable(), costly + zero);
  // Outside the grid: lethal.
  EXPECT_EQ(costmap.Class(-1, 0), CellClass::kLethal);
  EXPECT_EQ(costmap.Class(0, 41), CellClass::kLethal);
}

TEST(CostmapTest, UnknownCellsAreLethalUnlessConfigured) {
  grid::OccupancyGrid grid = FreeGrid(30, 10);
  grid.SetLogOdds(15, 5, 0.f);  // unknown
  CostmapOptions lethal;
  const Costmap a(grid, lethal);
  EXPECT_EQ(a.Class(15, 5), CellClass::kLethal);
  EXPECT_EQ(a.Class(17, 5), CellClass::kInscribed);  // 0.10 m from the unknown cell
  CostmapOptions free = lethal;
  free.unknown_is_lethal = false;
  const Costmap b(grid, free);
  EXPECT_EQ(b.Class(15, 5), CellClass::kFree);
  EXPECT_EQ(b.Class(17, 5), CellClass::kFree);
  EXPECT_EQ(b.Cost(15, 5), 0.0);  // no obstacle at all
}

TEST(CostmapTest, MoveCostsAreIntegerOctileWithoutCornerCutting) {
  EXPECT_EQ(Costmap::kUnitsPerCell, 256u);
  EXPECT_EQ(Costmap::StraightCost(128, 128), 256u);
  EXPECT_EQ(Costmap::DiagonalCost(128, 128), 362u);  // 256 sqrt(2) = 362.04
  EXPECT_EQ(Costmap::OctileCost(3, 1), 2 * 256u + 362u);
  EXPECT_EQ(Costmap::OctileCost(-2, 5), 3 * 256u + 2 * 362u);
  EXPECT_EQ(Costmap::OctileCost(0, 0), 0u);
  // The fixed-point factor never exceeds sqrt(2) by more than 1 unit in 10^5.
  for (uint32_t s = 2; s < 60000; s += 97)
    EXPECT_LE(Costmap::DiagonalCost(s / 2, s - s / 2), std::sqrt(2.0) * s * (1 + 1e-5));

  grid::OccupancyGrid grid = FreeGrid(10, 10);
  Occupy(&grid, 5, 5);
  CostmapOptions options;
  options.robot_radius_m = 0.0;
  options.safety_margin_m = 0.0;
  options.cost_scale = 0.0;
  const Costmap costmap(grid, options);
  const int n = costmap.Node(4, 4);
  // +x, -x, +y, -y, then (+1,+1), (-1,+1), (+1,-1), (-1,-1).
  EXPECT_EQ(costmap.MoveCost(n, 0), 256u);
  EXPECT_EQ(costmap.MoveCost(n, 7), 362u);
  EXPECT_EQ(costmap.MoveCost(n, 4), kUnreachable);  // into the obstacle
  // From (4, 5) to (5, 6): passes the obstacle corner at (5, 5): not allowed, either way.
  EXPECT_EQ(costmap.MoveCost(costmap.Node(4, 5), 4), kUnreachable);
  EXPECT_EQ(costmap.MoveCost(costmap.Node(5, 6), 7), kUnreachable);
  // The padding around the grid is never traversable.
  EXPECT_EQ(costmap.MoveCost(costmap.Node(0, 0), 1), kUnreachable);
  EXPECT_EQ(costmap.NodeCell(costmap.Node(7, 3)), Eigen::Vector2i(7, 3));
}

TEST(CostmapTest, ComponentsSeparateRoomsAndNarrowGapsClose) {
  // Two rooms split by a wall at x = 20 with a gap of `gap` cells.
  for (const int gap : {0, 5, 12}) {
    grid::OccupancyGrid grid = FreeGrid(41, 40);
    for (int cy = 0; cy < 40; ++cy)
      if (cy < 15 || cy >= 15 + gap) Occupy(&grid, 20, cy);
    const Costmap costmap(grid);  // inscribed 0.22 m = 4.4 cells
    const int left = costmap.Component(costmap.Node(5, 20));
    const int right = costmap.Component(costmap.Node(35, 20));
    ASSERT_GE(left, 0);
    ASSERT_GE(right, 0);
    // A gap cell is free only if it is more than 4.4 cells from both ends: gap >= 9.
    EXPECT_EQ(left == right, gap >= 9) << "gap " << gap;
    EXPECT_EQ(costmap.Component(costmap.Node(20, 5)), -1);
    int total = 0;
    for (int c = 0; c < costmap.num_components(); ++c) total += costmap.ComponentSize(c);
    EXPECT_EQ(total, costmap.num_traversable());
  }
}

TEST(CostmapTest, SegmentChecksUseEveryTouchedCell) {
  grid::OccupancyGrid grid = FreeGrid(40, 40);
  Occupy(&grid, 20, 20);
  CostmapOptions options;
  options.robot_radius_m = 0.0;
  options.safety_margin_m = 0.0;
  options.cost_scale = 0.0;
  const Costmap costmap(grid, options);
  const auto& geo = costmap.geometry();
  // Straight through the obstacle; beside it; diagonally through its corner only.
  EXPECT_FALSE(costmap.SegmentIsTraversable(geo.CellCenter(10, 20), geo.CellCenter(30, 20)));
  EXPECT_TRUE(costmap.SegmentIsTraversable(geo.CellCenter(10, 21), geo.CellCenter(30, 21)));
  // (19, 21) -> (21, 19) passes exactly through the centre of (20, 20).
  EXPECT_FALSE(costmap.SegmentIsTraversable(geo.CellCenter(19, 21), geo.CellCenter(21, 19)));
  // (19, 20) -> (20, 21) crosses the grid point (20, 21) exactly: the side cells (20, 20)
  // (the obstacle) and (19, 21) count as touched.
  const Eigen::Vector2d a = geo.CellCenter(19, 20), b = geo.CellCenter(20, 21);
  EXPECT_FALSE(costmap.SegmentIsTraversable(a, b));
  EXPECT_TRUE(costmap.SegmentAvoidsLethal(geo.CellCenter(10, 21), geo.CellCenter(30, 21)));
  EXPECT_FALSE(costmap.SegmentIsTraversable(geo.CellCenter(10, 10), Eigen::Vector2d(-1.0, 0.5)));  // leaves the map
  EXPECT_FALSE(costmap.SegmentIsTraversable(Eigen::Vector2d(NAN, 0), geo.CellCenter(1, 1)));
  // Zero cost everywhere: the cost of a free segment is its length.
  const Eigen::Vector2d p(0.31, 0.12), q(1.73, 0.88);
  EXPECT_NEAR(costmap.SegmentCost(p, q), (q - p).norm(), 1e-12);
  EXPECT_TRUE(std::isinf(costmap.SegmentCost(geo.CellCenter(10, 20), geo.CellCenter(30, 20))));
}

TEST(CostmapTest, SegmentCostIsTheLineIntegralOfTheClearanceCost) {
  grid::OccupancyGrid grid = FreeGrid(60, 30);
  for (int cx = 0; cx < 60; ++cx) Occupy(&grid, cx, 0);
  const Costmap costmap(grid);
  // A slanted segment through the inflated band; reference: midpoint rule at 1/2000 cell.
  const Eigen::Vector2d a(0.4, 0.3), b(2.6, 1.2);
  ASSERT_TRUE(costmap.SegmentIsTraversable(a, b));
  const int n = 200000;
  double want = 0;
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector2i c = costmap.geometry().WorldToCell(a + (b - a) * ((i + 0.5) / n));
    want += (b - a).norm() / n * (1.0 + costmap.Cost(c.x(), c.y()));
  }
  EXPECT_GT(want, (b - a).norm() * 1.05);  // the band matters
  EXPECT_NEAR(costmap.SegmentCost(a, b), want, 1e-4 * want);
}

TEST(CostmapTest, ClearanceWithGradientMatchesTheDistanceField) {
  grid::OccupancyGrid grid = FreeGrid(50, 40);
  std::mt19937 rng(3);
  for (int i = 0; i < 12; ++i) Occupy(&grid, static_cast<int>(rng() % 50), static_cast<int>(rng() % 40));
  const Costmap costmap(grid);
  std::uniform_real_distribution<double> ux(0.1, 2.4), uy(0.1, 1.9);
  for (int i = 0; i < 200; ++i) {
    const Eigen::Vector2d p(ux(rng), uy(rng));
    Eigen::Vector2d g;
    const double d = costmap.ClearanceWithGradient(p, &g);
    EXPECT_NEAR(d, costmap.Clearance(p), 1e-9);
    // Central differences of the bilinear field over +-1 cell average the cell-wise
    // derivative; compare with a small step instead (the stencil is linear per cell).
    const double h = 1e-6;
    const double gx = (costmap.Clearance(p + Eigen::Vector2d(h, 0)) - costmap.Clearance(p - Eigen::Vector2d(h, 0))) / (2 * h);
    const double gy = (costmap.Clearance(p + Eigen::Vector2d(0, h)) - costmap.Clearance(p - Eigen::Vector2d(0, h))) / (2 * h);
    EXPECT_NEAR(g.x(), gx, 1e-3);
    EXPECT_NEAR(g.y(), gy, 1e-3);
  }
  Eigen::Vector2d g;
  EXPECT_EQ(costmap.ClearanceWithGradient(Eigen::Vector2d(-1, -1), &g), 0.0);
  EXPECT_EQ(g, Eigen::Vector2d::Zero());
}

}  // namespace
}  // namespace sonarfleet::planning
