// Log-odds occupancy grid: conversions, clamping, thresholds and states, and
// StateAt() through a rotated, offset origin.
#include "core/grid/occupancy_grid.h"

#include <gtest/gtest.h>

#include <cmath>

namespace sonarfleet::grid {
namespace {

GridGeometry Geometry(int w, int h, geometry::Pose2 origin = {}) {
  GridGeometry g;
  g.resolution_m = 0.1;
  g.origin = origin;
  g.width = w;
  g.height = h;
  return g;
}

// Conversions go through float: log-odds carry ~6e-8 relative error, which moves a
// probability near 0.5 by at most ~p(1-p) * 6e-8 * |l|; 1e-6 covers |l| <= 14.
constexpr double kProbTol = 1e-6;

TEST(LogOddsTest, KnownValuesAndRoundTrip) {
  EXPECT_FLOAT_EQ(ProbabilityToLogOdds(0.5), 0.f);
  EXPECT_DOUBLE_EQ(LogOddsToProbability(0.f), 0.5);
  EXPECT_NEAR(ProbabilityToLogOdds(0.9), std::log(9.0), 1e-6);
  EXPECT_NEAR(ProbabilityToLogOdds(0.1), -std::log(9.0), 1e-6);
  EXPECT_NEAR(LogOddsToProbability(static_cast<float>(std::log(3.0))), 0.75, kProbTol);
  for (double p = 0.01; p < 1.0; p += 0.01) EXPECT_NEAR(LogOddsToProbability(ProbabilityToLogOdds(p)), p, kProbTol);
}

TEST(LogOddsTest, ExtremeProbabilitiesStayFinite) {
  // p is clamped to [1e-6, 1 - 1e-6]: log-odds of about -+13.8.
  const float l0 = ProbabilityToLogOdds(0.0), l1 = ProbabilityToLogOdds(1.0);
  EXPECT_TRUE(std::isfinite(l0));
  EXPECT_TRUE(std::isfinite(l1));
  EXPECT_NEAR(l0, std::log(1e-6 / (1 - 1e-6)), 1e-5);
  EXPECT_NEAR(l1, -l0, 1e-5);
  EXPECT_FLOAT_EQ(ProbabilityToLogOdds(-3.0), l0);
  EXPECT_FLOAT_EQ(ProbabilityToLogOdds(7.0), l1);
  EXPECT_NEAR(LogOddsToProbability(100.f), 1.0, 1e-15);
  EXPECT_NEAR(LogOddsToProbability(-100.f), 0.0, 1e-15);
}

TEST(OccupancyGridTest, StartsUnknown) {
  const OccupancyGrid grid(Geometry(5, 3));
  EXPECT_EQ(grid.width(), 5);
  EXPECT_EQ(grid.height(), 3);
  ASSERT_EQ(grid.log_odds().size(), 15u);
  for (int cy = 0; cy < 3; ++cy)
    for (int cx = 0; cx < 5; ++cx) {
      EXPECT_EQ(grid.LogOdds(cx, cy), 0.f);
      EXPECT_EQ(grid.State(cx, cy), CellState::kUnknown);
      EXPECT_DOUBLE_EQ(grid.Probability(cx, cy), 0.5);
    }
}

TEST(OccupancyGridTest, AddLogOddsAccumulatesAndClamps) {
  OccupancyGridOptions o;
  o.log_odds_min = -2.0f;
  o.log_odds_max = 3.0f;
  OccupancyGrid grid(Geometry(4, 4), o);
  grid.AddLogOdds(1, 2, 0.85f);
  grid.AddLogOdds(1, 2, 0.85f);
  EXPECT_FLOAT_EQ(grid.LogOdds(1, 2), 1.7f);
  for (int i = 0; i < 10; ++i) grid.AddLogOdds(1, 2, 0.85f);
  EXPECT_EQ(grid.LogOdds(1, 2), 3.0f);
  // Clamping means evidence saturates: one miss after many hits comes straight down.
  grid.AddLogOdds(1, 2, -0.5f);
  EXPECT_FLOAT_EQ(grid.LogOdds(1, 2), 2.5f);
  for (int i = 0; i < 20; ++i) grid.AddLogOdds(1, 2, -0.4f);
  EXPECT_EQ(grid.LogOdds(1, 2), -2.0f);
  // Only that cell changed; the buffer is row-major.
  EXPECT_EQ(grid.log_odds()[grid.geometry().Index(1, 2)], -2.0f);
  for (int cy = 0; cy < 4; ++cy)
    for (int cx = 0; cx < 4; ++cx) {
      if (cx != 1 || cy != 2) {
        EXPECT_EQ(grid.LogOdds(cx, cy), 0.f);
      }
    }
}

TEST(OccupancyGridTest, SetLogOddsAndProbabilityClamp) {
  const OccupancyGridOptions o;  // +-4.6
  OccupancyGrid grid(Geometry(2, 2), o);
  grid.SetLogOdds(0, 0, 50.f);
  EXPECT_EQ(grid.LogOdds(0, 0), o.log_odds_max);
  grid.SetLogOdds(0, 0, -50.f);
  EXPECT_EQ(grid.LogOdds(0, 0), o.log_odds_min);
  grid.SetProbability(1, 1, 1.0);
  EXPECT_EQ(grid.LogOdds(1, 1), o.log_odds_max);
  // The clamp is "about p = 0.99" (header): 1 / (1 + e^-4.6) = 0.99005.
  EXPECT_NEAR(grid.Probability(1, 1), 1.0 / (1.0 + std::exp(-4.6)), kProbTol);
  grid.SetProbability(1, 0, 0.3);
  EXPECT_NEAR(grid.Probability(1, 0), 0.3, kProbTol);
}

TEST(OccupancyGridTest, ThresholdsAreStrict) {
  // Default thresholds: occupied above 0.65, free below 0.196 (map_server).
  OccupancyGrid grid(Geometry(8, 1));
  const double ps[] = {0.99, 0.66, 0.65, 0.64, 0.5, 0.2, 0.196, 0.19};
  const CellState want[] = {CellState::kOccupied, CellState::kOccupied, CellState::kUnknown, CellState::kUnknown,
                            CellState::kUnknown,  CellState::kUnknown,  CellState::kUnknown, CellState::kFree};
  for (int i = 0; i < 8; ++i) grid.SetProbability(i, 0, ps[i]);
  for (int i = 0; i < 8; ++i) {
    EXPECT_EQ(grid.State(i, 0), want[i]) << "p = " << ps[i];
    EXPECT_EQ(grid.IsOccupied(i, 0), want[i] == CellState::kOccupied);
    EXPECT_EQ(grid.IsFree(i, 0), want[i] == CellState::kFree);
  }
}

TEST(OccupancyGridTest, CustomThresholds) {
  OccupancyGridOptions o;
  o.occupied_threshold = 0.9;
  o.free_threshold = 0.4;
  OccupancyGrid grid(Geometry(3, 1), o);
  grid.SetProbability(0, 0, 0.85);  // occupied by default, unknown here
  grid.SetProbability(1, 0, 0.35);  // unknown by default, free here
  grid.SetProbability(2, 0, 0.95);
  EXPECT_EQ(grid.State(0, 0), CellState::kUnknown);
  EXPECT_EQ(grid.State(1, 0), CellState::kFree);
  EXPECT_EQ(grid.State(2, 0), CellState::kOccupied);
}

TEST(OccupancyGridTest, OutsideIsUnknown) {
  OccupancyGrid grid(Geometry(3, 3));
  for (int cy = 0; cy < 3; ++cy)
    for (int cx = 0; cx < 3; ++cx) grid.SetProbability(cx, cy, 0.99);
  EXPECT_EQ(grid.State(-1, 0), CellState::kUnknown);
  EXPECT_EQ(grid.State(0, 3), CellState::kUnknown);
  EXPECT_EQ(grid.State(3, 3), CellState::kUnknown);
  EXPECT_FALSE(grid.IsOccupied(3, 0));
}

TEST(OccupancyGridTest, StateAtUsesTheOriginPose) {
  // Origin at (2, -1) rotated +90 deg: cell (cx, cy) spans map x in [2 - (cy+1) res, 2 - cy res],
  // map y in [-1 + cx res, -1 + (cx+1) res].
  OccupancyGrid grid(Geometry(10, 5, geometry::Pose2(2.0, -1.0, M_PI / 2)));
  grid.SetProbability(7, 3, 0.99);
  grid.SetProbability(1, 0, 0.01);
  EXPECT_EQ(grid.StateAt(Eigen::Vector2d(2.0 - 0.35, -1.0 + 0.75)), CellState::kOccupied);
  EXPECT_EQ(grid.StateAt(grid.geometry().CellCenter(7, 3)), CellState::kOccupied);
  EXPECT_EQ(grid.StateAt(Eigen::Vector2d(2.0 - 0.05, -1.0 + 0.15)), CellState::kFree);
  // The same offsets without the rotation would be a different, unknown cell.
  EXPECT_EQ(grid.StateAt(Eigen::Vector2d(2.0 + 0.75, -1.0 + 0.35)), CellState::kUnknown);
  EXPECT_EQ(grid.StateAt(Eigen::Vector2d(0.0, 0.0)), CellState::kUnknown);
}

TEST(OccupancyGridTest, EmptyGrid) {
  const OccupancyGrid grid(Geometry(0, 0));
  EXPECT_TRUE(grid.log_odds().empty());
  EXPECT_EQ(grid.State(0, 0), CellState::kUnknown);
}

}  // namespace
}  // namespace sonarfleet::grid
