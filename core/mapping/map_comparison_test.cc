// Map comparison: identical maps score 1, a one-cell shift is within tolerance and a
// two-cell one is not, phantom and missed cells change precision and recall exactly, the
// visibility mask hides what no ray reaches, mismatched geometry is an error.
#include "core/mapping/map_comparison.h"

#include <gtest/gtest.h>

#include "core/common/testing/test_grids.h"

namespace sonarfleet::mapping {
namespace {

using testing_support::FreeGrid;
using testing_support::WalledRoom;

// A free 40 x 40 grid with a vertical wall, one cell thick, at column x.
grid::OccupancyGrid Wall(int x) {
  grid::OccupancyGrid g = FreeGrid(40, 40);
  for (int cy = 5; cy < 35; ++cy) g.SetProbability(x, cy, 0.99);
  return g;
}

TEST(MapComparisonTest, IdenticalMapsScoreOne) {
  const auto c = CompareMaps(Wall(20), Wall(20));
  ASSERT_TRUE(c.ok()) << c.error();
  EXPECT_EQ(c->map_occupied, 30);
  EXPECT_DOUBLE_EQ(c->precision, 1.0);
  EXPECT_DOUBLE_EQ(c->recall, 1.0);
  EXPECT_DOUBLE_EQ(c->f1, 1.0);
  EXPECT_DOUBLE_EQ(c->free_agreement, 1.0);
}

TEST(MapComparisonTest, ToleranceIsOneCell) {
  EXPECT_DOUBLE_EQ(CompareMaps(Wall(21), Wall(20))->f1, 1.0);
  EXPECT_DOUBLE_EQ(CompareMaps(Wall(22), Wall(20))->f1, 0.0);
  MapComparisonOptions strict;
  strict.tolerance_cells = 0;
  EXPECT_DOUBLE_EQ(CompareMaps(Wall(21), Wall(20), nullptr, strict)->f1, 0.0);
}

TEST(MapComparisonTest, PhantomsAndMissedCellsCountExactly) {
  grid::OccupancyGrid map = Wall(20);
  for (int cy = 5; cy < 15; ++cy) map.SetProbability(20, cy, 0.5);   // 10 wall cells missed (unknown)
  for (int cy = 5; cy < 25; ++cy) map.SetProbability(5, cy, 0.99);   // 20 phantom cells
  const auto c = CompareMaps(map, Wall(20));
  ASSERT_TRUE(c.ok());
  EXPECT_EQ(c->map_occupied, 40);
  EXPECT_EQ(c->map_occupied_true, 20);
  EXPECT_DOUBLE_EQ(c->precision, 0.5);
  // Wall cells 5..14 are missed except 14, whose neighbour 15 is found: 21 of 30 found.
  EXPECT_EQ(c->reference_occupied_found, 21);
  EXPECT_DOUBLE_EQ(c->recall, 21.0 / 30.0);
  // Free: the map has 20 phantom cells fewer and 10 unknown ones; none are wrong.
  EXPECT_DOUBLE_EQ(c->free_precision, 1.0);
  EXPECT_DOUBLE_EQ(c->free_recall, (1600.0 - 30 - 20) / (1600.0 - 30));
}

TEST(MapComparisonTest, MaskLimitsRecallToWhatWasVisible) {
  // A room split by a wall at column 20: from the left half the right half is hidden.
  grid::OccupancyGrid truth = WalledRoom(40, 40, 1);
  for (int cy = 0; cy < 40; ++cy) truth.SetProbability(20, cy, 0.99);
  const std::vector<Eigen::Vector2d> at = {truth.geometry().CellCenter(10, 20)};
  const auto mask = VisibleMask(truth, at, 5.0);
  EXPECT_TRUE(mask[truth.geometry().Index(10, 20)]);
  EXPECT_TRUE(mask[truth.geometry().Index(20, 20)]);   // the dividing wall's face
  EXPECT_FALSE(mask[truth.geometry().Index(30, 20)]);  // behind it
  EXPECT_FALSE(mask[truth.geometry().Index(39, 20)]);
  // A map of the left half only has full recall under the mask, half without it.
  grid::OccupancyGrid left = truth;
  for (int cy = 0; cy < 40; ++cy)
    for (int cx = 21; cx < 40; ++cx) left.SetProbability(cx, cy, 0.5);
  EXPECT_DOUBLE_EQ(CompareMaps(left, truth, &mask)->recall, 1.0);
  EXPECT_LT(CompareMaps(left, truth)->recall, 0.8);
}

TEST(MapComparisonTest, FacingMaskDropsWallsSeenAtGrazingIncidence) {
  // From a point 0.2 m above a long wall, the wall far along it is seen at > 80 deg.
  grid::OccupancyGrid truth = FreeGrid(200, 40);
  for (int cx = 0; cx < 200; ++cx) truth.SetProbability(cx, 10, 0.99);
  const Eigen::Vector2d p = truth.geometry().CellCenter(20, 14);
  const auto any = VisibleMask(truth, {p}, 4.0);
  const auto facing = VisibleMask(truth, {p}, 4.0, 30.0 * M_PI / 180.0);
  int far_any = 0, far_facing = 0;  // wall cells 2-4 m along, seen at 84-87 deg
  for (int cx = 60; cx < 100; ++cx) {
    far_any += any[truth.geometry().Index(cx, 10)];
    far_facing += facing[truth.geometry().Index(cx, 10)];
  }
  EXPECT_GT(far_any, 2);  // 720 rays: about one in 8 of these cells is hit
  EXPECT_EQ(far_facing, 0);
  EXPECT_TRUE(facing[truth.geometry().Index(20, 10)]);  // straight below: facing
}

TEST(MapComparisonTest, DifferentGeometryIsAnError) {
  const auto c = CompareMaps(FreeGrid(40, 40), FreeGrid(40, 41));
  ASSERT_FALSE(c.ok());
  EXPECT_NE(c.error().find("same geometry"), std::string::npos);
  std::vector<uint8_t> short_mask(10, 1);
  EXPECT_FALSE(CompareMaps(FreeGrid(40, 40), FreeGrid(40, 40), &short_mask).ok());
}

}  // namespace
}  // namespace sonarfleet::mapping
