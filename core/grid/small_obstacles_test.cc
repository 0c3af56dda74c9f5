#include "core/grid/small_obstacles.h"

#include <gtest/gtest.h>

#include "core/common/testing/test_grids.h"

namespace sonarfleet::grid {
namespace {

TEST(SmallObstacleMaskTest, MarksPostsButNotWallsOrLongBars) {
  OccupancyGrid map = testing_support::WalledRoom(40, 30);  // 2-cell walls, 5 cm cells
  map.SetProbability(10, 10, 0.99);                          // a 5 cm leg
  for (int dx = 0; dx < 3; ++dx)
    for (int dy = 0; dy < 3; ++dy) map.SetProbability(20 + dx, 10 + dy, 0.99);  // a 15 cm post
  for (int dx = 0; dx < 4; ++dx) map.SetProbability(10 + dx, 20, 0.99);         // a 20 cm bar
  map.SetProbability(2, 15, 0.99);  // touches the wall (diagonal counts): part of it
  const std::vector<uint8_t> mask = SmallObstacleMask(map, 0.15);
  const GridGeometry& g = map.geometry();
  EXPECT_EQ(mask[g.Index(10, 10)], 1);
  EXPECT_EQ(mask[g.Index(21, 11)], 1);
  EXPECT_EQ(mask[g.Index(22, 12)], 1);
  EXPECT_EQ(mask[g.Index(11, 20)], 0);
  EXPECT_EQ(mask[g.Index(2, 15)], 0);
  EXPECT_EQ(mask[g.Index(0, 0)], 0);
  EXPECT_EQ(mask[g.Index(5, 5)], 0);  // free
  int marked = 0;
  for (uint8_t m : mask) marked += m;
  EXPECT_EQ(marked, 1 + 9);
  // 10 cm: the 15 cm post is no longer small; off marks nothing.
  EXPECT_EQ(SmallObstacleMask(map, 0.10)[g.Index(21, 11)], 0);
  EXPECT_EQ(SmallObstacleMask(map, 0.10)[g.Index(10, 10)], 1);
  for (uint8_t m : SmallObstacleMask(map, 0.0)) EXPECT_EQ(m, 0);
}

}  // namespace
}  // namespace sonarfleet::grid
