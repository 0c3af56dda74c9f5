// FarExploreTarget on hand-made rooms: out through the door of a closed room, away from
// where the robot has been, and no target where none can be.
#include "core/navigation/explore_target.h"

#include <gtest/gtest.h>

#include "core/common/testing/test_grids.h"

namespace sonarfleet::navigation {
namespace {

using testing_support::FreeRect;
using testing_support::RectRooms;

// Room A (3 x 3 m) with a 0.8 m door east into room B (6 x 3 m).
planning::Costmap TwoRooms() {
  return planning::Costmap(RectRooms(10.0, 3.4, {{0.2, 0.2, 3.0, 3.2}, {3.0, 1.2, 3.8, 2.0}, {3.8, 0.2, 9.8, 3.2}}));
}

TEST(FarExploreTarget, LeadsOutOfAClosedRoomThroughItsDoor) {
  const planning::Costmap costmap = TwoRooms();
  ExploreTargetOptions o;
  o.max_path_m = 8.0;
  const auto target = FarExploreTarget(costmap, {1.0, 1.7}, {}, o);
  ASSERT_TRUE(target.has_value());
  EXPECT_GT(target->x(), 3.8) << "in room B, beyond the door";
  EXPECT_TRUE(costmap.IsTraversable(costmap.geometry().WorldToCell(*target).x(),
                                    costmap.geometry().WorldToCell(*target).y()));
}

TEST(FarExploreTarget, PrefersWhereTheRobotHasNotBeen) {
  // A 12 m corridor, the robot in the middle: both ends are as far; the east half visited.
  const planning::Costmap costmap(RectRooms(12.0, 3.0, {{0.2, 1.0, 11.8, 2.0}}));
  ExploreTargetOptions o;
  o.max_path_m = 5.0;
  std::vector<Eigen::Vector2d> visited;
  for (double x = 6.0; x <= 11.0; x += 0.5) visited.push_back({x, 1.5});
  const auto west = FarExploreTarget(costmap, {6.0, 1.5}, visited, o);
  ASSERT_TRUE(west.has_value());
  EXPECT_LT(west->x(), 3.0);  // 5 m of path cost, clearance cost included
  for (Eigen::Vector2d& v : visited) v.x() = 12.0 - v.x();  // now the west half
  const auto east = FarExploreTarget(costmap, {6.0, 1.5}, visited, o);
  ASSERT_TRUE(east.has_value());
  EXPECT_GT(east->x(), 9.0);
}

TEST(FarExploreTarget, NoneFromAnObstacleOrWhenNothingIsFarEnough) {
  const planning::Costmap costmap = TwoRooms();
  EXPECT_FALSE(FarExploreTarget(costmap, {0.05, 0.05}, {}).has_value()) << "start in the wall";
  EXPECT_FALSE(FarExploreTarget(costmap, {-5.0, 1.0}, {}).has_value()) << "start off the map";
  ExploreTargetOptions o;
  o.min_path_m = 30.0;
  o.max_path_m = 40.0;
  EXPECT_FALSE(FarExploreTarget(costmap, {1.0, 1.7}, {}, o).has_value()) << "the rooms hold no 30 m path";
}

}  // namespace
}  // namespace sonarfleet::navigation
