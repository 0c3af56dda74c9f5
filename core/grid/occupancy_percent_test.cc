#include "core/grid/occupancy_percent.h"

#include <gtest/gtest.h>

#include <cmath>

namespace sonarfleet::grid {
namespace {

GridGeometry Geometry(int width, int height) {
  GridGeometry g;
  g.resolution_m = 0.1;
  g.origin = geometry::Pose2(-1.0, 2.0, 0.0);
  g.width = width;
  g.height = height;
  return g;
}

TEST(OccupancyPercentTest, EveryPercentValueRoundTrips) {
  // 101 cells holding -1..99 and one holding 100.
  const GridGeometry g = Geometry(102, 1);
  std::vector<int8_t> cells;
  for (int k = -1; k <= 100; ++k) cells.push_back(static_cast<int8_t>(k));
  const OccupancyGrid grid = FromOccupancyPercent(g, cells);
  const std::vector<int8_t> back = ToOccupancyPercent(grid);
  ASSERT_EQ(back.size(), cells.size());
  for (size_t i = 0; i < cells.size(); ++i) {
    // 50 % is log-odds 0, which the grid reads as "never observed".
    const int8_t expected = cells[i] == 50 ? kPercentUnknown : cells[i];
    EXPECT_EQ(back[i], expected) << "percent " << int(cells[i]);
  }
}

TEST(OccupancyPercentTest, EndpointsLandOnTheClampsAndUnknownOnZero) {
  const OccupancyGridOptions options;
  const OccupancyGrid grid = FromOccupancyPercent(Geometry(3, 1), {0, 100, -1}, options);
  EXPECT_EQ(grid.LogOdds(0, 0), options.log_odds_min);
  EXPECT_EQ(grid.LogOdds(1, 0), options.log_odds_max);
  EXPECT_EQ(grid.LogOdds(2, 0), 0.f);
  EXPECT_EQ(grid.State(0, 0), CellState::kFree);
  EXPECT_EQ(grid.State(1, 0), CellState::kOccupied);
  EXPECT_EQ(grid.State(2, 0), CellState::kUnknown);
}

TEST(OccupancyPercentTest, OutOfRangeValuesAreUnknown) {
  const OccupancyGrid grid = FromOccupancyPercent(Geometry(3, 1), {101, -2, -128});
  for (int cx = 0; cx < 3; ++cx) {
    EXPECT_EQ(grid.LogOdds(cx, 0), 0.f);
  }
}

TEST(OccupancyPercentTest, RowMajorFromTheLowerLeftCell) {
  const GridGeometry g = Geometry(3, 2);
  std::vector<int8_t> cells(6, 0);
  cells[1 * 3 + 2] = 100;  // cx = 2, cy = 1: the top-right cell
  const OccupancyGrid grid = FromOccupancyPercent(g, cells);
  for (int cy = 0; cy < 2; ++cy) {
    for (int cx = 0; cx < 3; ++cx) {
      EXPECT_EQ(grid.IsOccupied(cx, cy), cx == 2 && cy == 1) << cx << "," << cy;
    }
  }
  EXPECT_EQ(ToOccupancyPercent(grid)[5], 100);
}

// Rounding to whole percent must not move a cell across a threshold: sweep log-odds
// finely, including values within float precision of both thresholds.
void ExpectStatesSurviveSweep(const OccupancyGridOptions& options) {
  std::vector<float> values;
  for (float l = options.log_odds_min; l <= options.log_odds_max; l += 0.001f) values.push_back(l);
  for (double p : {options.occupied_threshold, options.free_threshold}) {
    const float t = ProbabilityToLogOdds(p);
    for (int i = -3; i <= 3; ++i) {
      float v = t;
      for (int j = 0; j < std::abs(i); ++j) v = std::nextafter(v, i < 0 ? -10.f : 10.f);
      values.push_back(v);
    }
  }
  GridGeometry g = Geometry(static_cast<int>(values.size()), 1);
  OccupancyGrid grid(g, options);
  for (size_t i = 0; i < values.size(); ++i) grid.SetLogOdds(static_cast<int>(i), 0, values[i]);
  const OccupancyGrid back = FromOccupancyPercent(g, ToOccupancyPercent(grid), options);
  int num_occupied = 0, num_free = 0, num_unknown = 0;
  for (int cx = 0; cx < g.width; ++cx) {
    ASSERT_EQ(back.State(cx, 0), grid.State(cx, 0))
        << "log-odds " << grid.LogOdds(cx, 0) << " p " << grid.Probability(cx, 0);
    // The value survives to within one percent step (rounding, or the neighbour a nudge
    // picks); the clamps map to 0 / 100 by design.
    const float l = grid.LogOdds(cx, 0);
    if (l > options.log_odds_min && l < options.log_odds_max) {
      EXPECT_NEAR(back.Probability(cx, 0), grid.Probability(cx, 0), 0.01 + 1e-6);
    }
    num_occupied += grid.IsOccupied(cx, 0);
    num_free += grid.IsFree(cx, 0);
    num_unknown += grid.State(cx, 0) == CellState::kUnknown;
  }
  // The sweep exercises all three states.
  EXPECT_GT(num_occupied, 0);
  EXPECT_GT(num_free, 0);
  EXPECT_GT(num_unknown, 0);
}

TEST(OccupancyPercentTest, StatesSurviveAtDefaultThresholds) {
  ExpectStatesSurviveSweep(OccupancyGridOptions());
}

TEST(OccupancyPercentTest, StatesSurviveAtOtherThresholds) {
  OccupancyGridOptions options;
  options.occupied_threshold = 0.555;
  options.free_threshold = 0.445;
  options.log_odds_min = -2.f;
  options.log_odds_max = 3.f;
  ExpectStatesSurviveSweep(options);
}

TEST(OccupancyPercentTest, PercentStateMatchesThresholds) {
  const OccupancyGridOptions options;  // 0.65 / 0.196, strict comparisons
  EXPECT_EQ(PercentState(65, options), CellState::kUnknown);
  EXPECT_EQ(PercentState(66, options), CellState::kOccupied);
  EXPECT_EQ(PercentState(20, options), CellState::kUnknown);
  EXPECT_EQ(PercentState(19, options), CellState::kFree);
  EXPECT_EQ(PercentState(kPercentUnknown, options), CellState::kUnknown);
}

TEST(OccupancyPercentTest, EmptyGrid) {
  const OccupancyGrid grid = FromOccupancyPercent(Geometry(0, 0), {});
  EXPECT_TRUE(ToOccupancyPercent(grid).empty());
}

}  // namespace
}  // namespace sonarfleet::grid
