#include "core/slam/multires_grid.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

namespace sonarfleet::slam {
namespace {

using geometry::Pose2;

double Sigmoid(double l) { return 1.0 / (1.0 + std::exp(-l)); }

TEST(MultiResolutionGrid, LevelsDoubleTheirResolution) {
  MultiResolutionGridOptions o;
  o.num_levels = 4;
  const MultiResolutionGrid grid(o);
  ASSERT_EQ(grid.num_levels(), 4);
  for (int k = 0; k < 4; ++k) EXPECT_DOUBLE_EQ(grid.level(k).resolution_m(), 0.05 * std::pow(2.0, k));
}

// One beam along +x: the cells it crosses get one free update, the endpoint cell one
// occupied update, on every level; a second scan applies each update once more.
TEST(MultiResolutionGrid, RayClearsFreeCellsAndMarksTheEndpoint) {
  MultiResolutionGridOptions o;
  MultiResolutionGrid grid(o);
  const std::vector<Eigen::Vector2d> pts = {{2.02, 0.02}};
  grid.Integrate(Pose2(0.0, 0.0, 0.0), Eigen::Vector2d(0.01, 0.01), pts);
  for (int k = 0; k < grid.num_levels(); ++k) {
    const GridLevel& l = grid.level(k);
    EXPECT_NEAR(l.ProbabilityAt({2.02, 0.02}), Sigmoid(o.log_odds_occupied), 1e-5) << "level " << k;
    EXPECT_NEAR(l.ProbabilityAt({1.0, 0.02}), Sigmoid(o.log_odds_free), 1e-5) << "level " << k;
    EXPECT_NEAR(l.ProbabilityAt({0.02, 0.5}), 0.5, 1e-6) << "untouched cell, level " << k;
    EXPECT_NEAR(l.ProbabilityAt({3.0, 0.02}), 0.5, 1e-6) << "beyond the endpoint, level " << k;
  }
  grid.Integrate(Pose2(0.0, 0.0, 0.0), Eigen::Vector2d(0.01, 0.01), pts);
  EXPECT_NEAR(grid.level(0).ProbabilityAt({2.02, 0.02}), Sigmoid(std::min(2 * o.log_odds_occupied, o.log_odds_max)),
              1e-5);  // clamped
  EXPECT_NEAR(grid.level(0).ProbabilityAt({1.0, 0.02}), Sigmoid(2 * o.log_odds_free), 1e-5);
  EXPECT_EQ(grid.num_integrated(), 2);
}

// Many beams cross the same cells and end in the same one: each cell changes once per
// scan, and a cell that is both crossed and hit ends occupied (not occupied + free).
TEST(MultiResolutionGrid, EachCellChangesOncePerScanAndOccupiedWins) {
  MultiResolutionGridOptions o;
  MultiResolutionGrid grid(o);
  std::vector<Eigen::Vector2d> pts = {{1.02, 0.02}, {1.03, 0.03}, {2.02, 0.02}};  // (1.02) is crossed by the third
  grid.Integrate(Pose2(), Eigen::Vector2d(0.01, 0.01), pts);
  EXPECT_NEAR(grid.level(0).ProbabilityAt({1.02, 0.02}), Sigmoid(o.log_odds_occupied), 1e-5);
  EXPECT_NEAR(grid.level(0).ProbabilityAt({0.5, 0.02}), Sigmoid(o.log_odds_free), 1e-5);
}

// Hector eq. (6)-(7): between two cell centres the value is linear and the gradient is the
// difference over the resolution.
TEST(MultiResolutionGrid, BilinearValueAndGradientBetweenCellCentres) {
  MultiResolutionGridOptions o;
  o.num_levels = 1;
  MultiResolutionGrid grid(o);
  // A column of endpoints at x in cell 40 ([2.00, 2.05)), seen from x = 0: cells 0..39 free.
  std::vector<Eigen::Vector2d> pts;
  for (double y = -0.5; y <= 0.5; y += 0.01) pts.push_back({2.025, y});
  grid.Integrate(Pose2(), Eigen::Vector2d(0.0, 0.0), pts);
  const GridLevel& l = grid.level(0);
  const double occ = Sigmoid(o.log_odds_occupied), fr = Sigmoid(o.log_odds_free);
  Eigen::Vector2d g;
  // Cell centres: free cell 39 at x = 1.975, occupied cell 40 at x = 2.025.
  EXPECT_NEAR(l.Value({2.025, 0.025}, &g), occ, 1e-5);
  // (a = 0 sits on a cell border in floating point)
  for (double a : {0.1, 0.25, 0.5, 0.9}) {
    const double v = l.Value({1.975 + 0.05 * a, 0.025}, &g);
    EXPECT_NEAR(v, fr + a * (occ - fr), 1e-5) << a;
    EXPECT_NEAR(g.x(), (occ - fr) / 0.05, 1e-3) << a;
    EXPECT_NEAR(g.y(), 0.0, 1e-3) << a;
  }
}

// A scan far from everything grows the map; what was mapped keeps its place and value.
TEST(MultiResolutionGrid, GrowingKeepsMappedCells) {
  MultiResolutionGridOptions o;
  o.growth_margin_m = 1.0;
  MultiResolutionGrid grid(o);
  grid.Integrate(Pose2(), Eigen::Vector2d::Zero(), {{1.02, 0.02}});
  const int w0 = grid.level(0).width();
  const double before = grid.level(0).ProbabilityAt({1.02, 0.02});
  grid.Integrate(Pose2(-40, 25, 0.3), Eigen::Vector2d::Zero(), {{1.0, 0.0}});
  EXPECT_GT(grid.level(0).width(), w0);
  EXPECT_FLOAT_EQ(grid.level(0).ProbabilityAt({1.02, 0.02}), before);
  EXPECT_GT(grid.level(0).ProbabilityAt(Pose2(-40, 25, 0.3) * Eigen::Vector2d(1.0, 0.0)), 0.8);
}

// A diverged pose far away must not make the map allocate without bound.
TEST(MultiResolutionGrid, RefusesToGrowBeyondTheMaximumExtent) {
  MultiResolutionGridOptions o;
  o.max_extent_m = 100.0;
  MultiResolutionGrid grid(o);
  ASSERT_TRUE(grid.Integrate(Pose2(), Eigen::Vector2d::Zero(), {{1.0, 0.0}}));
  const int w = grid.level(0).width();
  EXPECT_FALSE(grid.Integrate(Pose2(5000, 0, 0), Eigen::Vector2d::Zero(), {{1.0, 0.0}}));
  EXPECT_FALSE(grid.Integrate(Pose2(), Eigen::Vector2d::Zero(), {{NAN, 0.0}}));
  EXPECT_EQ(grid.level(0).width(), w);
  EXPECT_EQ(grid.num_integrated(), 1);
  EXPECT_EQ(grid.num_refused(), 2);
}

}  // namespace
}  // namespace sonarfleet::slam

namespace sonarfleet::slam {
namespace {

TEST(MultiResolutionGrid, ObservedAtTellsSeenFromNeverSeenCells) {
  MultiResolutionGrid map;
  // One beam along x to a wall point at 2 m: the ray and the endpoint are observed, the
  // cells beyond the endpoint and beside the ray are not.
  ASSERT_TRUE(map.Integrate(geometry::Pose2(), Eigen::Vector2d::Zero(), {Eigen::Vector2d(2.0, 0.0)}));
  const GridLevel& fine = map.level(0);
  EXPECT_TRUE(fine.ObservedAt({1.0, 0.0}));
  EXPECT_TRUE(fine.ObservedAt({2.0, 0.0}));
  EXPECT_FALSE(fine.ObservedAt({2.3, 0.0}));
  EXPECT_FALSE(fine.ObservedAt({1.0, 0.5}));
  EXPECT_FALSE(fine.ObservedAt({500.0, 0.0}));  // outside the grid
}

}  // namespace
}  // namespace sonarfleet::slam
