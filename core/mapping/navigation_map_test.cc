// The rig's navigation map from its laser and sonar maps: laser walls, sonar-only glass,
// table tops closed over the legs the laser sees (not over the aisles between them), no
// sonar obstacle where the rig drove.
#include "core/mapping/navigation_map.h"

#include <gtest/gtest.h>

#include "core/common/testing/test_grids.h"

namespace sonarfleet::mapping {
namespace {

// A 10 x 8 m room at 5 cm with a column of three 0.6 x 1.2 m tables at x 4.0-4.6 m, tops
// from y = 1.0, 3.3, 5.6 m (aisles of 1.1 m between them), legs one cell at the corners.
constexpr int kX0 = 80, kX1 = 92;               // the tops' west and east edges (cells)
constexpr int kY0[3] = {20, 66, 112};           // their south edges; north ones at + 24
constexpr int kTopCells = 24;

struct Scene {
  grid::OccupancyGrid laser = testing_support::WalledRoom(200, 160);
  grid::OccupancyGrid sonar{laser.geometry()};
  std::vector<Eigen::Vector2d> path;
};

Scene MakeScene(bool drop_a_leg) {
  Scene s;
  for (int t = 0; t < 3; ++t)
    for (int cx : {kX0, kX1 - 1})
      for (int cy : {kY0[t], kY0[t] + kTopCells - 1})
        if (!(drop_a_leg && t == 2 && cx == kX0 && cy == kY0[t])) s.laser.SetProbability(cx, cy, 0.99);
  // Glass in the north wall at x 6-8 m: the laser sees through it, the sonar does not.
  for (int cx = 120; cx < 160; ++cx)
    for (int cy = 158; cy < 160; ++cy) s.laser.SetProbability(cx, cy, 0.01);
  // The sonar: the walls (one cell off, as its arcs are), the glass, the tops' west sides
  // only, and a phantom arc smeared across the first aisle where the rig drove.
  for (int cy = 0; cy < 160; ++cy)
    for (int cx = 0; cx < 200; ++cx) {
      const bool wall = cx == 2 || cy == 2 || cx == 197 || cy == 157;
      s.sonar.SetProbability(cx, cy, wall ? 0.99 : 0.2);
    }
  for (int cx = 120; cx < 160; ++cx) s.sonar.SetProbability(cx, 158, 0.99);
  for (int t = 0; t < 3; ++t)
    for (int cy = kY0[t]; cy < kY0[t] + kTopCells; ++cy) s.sonar.SetProbability(kX0 - 1, cy, 0.99);
  for (int cy = 47; cy < 63; ++cy) s.sonar.SetProbability(86, cy, 0.99);  // x 4.3 m, y 2.35-3.15 m
  for (double x = 1.0; x <= 9.0; x += 0.25) s.path.emplace_back(x, 2.75);
  return s;
}

bool OccupiedNear(const grid::OccupancyGrid& m, int cx, int cy) {
  for (int dy = -1; dy <= 1; ++dy)
    for (int dx = -1; dx <= 1; ++dx)
      if (m.IsOccupied(cx + dx, cy + dy)) return true;
  return false;
}

void ExpectTablesClosed(const grid::OccupancyGrid& m) {
  for (int t = 0; t < 3; ++t) {
    const int y0 = kY0[t], y1 = kY0[t] + kTopCells, ym = (y0 + y1) / 2, xm = (kX0 + kX1) / 2;
    EXPECT_TRUE(OccupiedNear(m, kX0, ym)) << "table " << t << " west";
    EXPECT_TRUE(OccupiedNear(m, kX1, ym)) << "table " << t << " east (never heard)";
    EXPECT_TRUE(OccupiedNear(m, xm, y0)) << "table " << t << " south";
    EXPECT_TRUE(OccupiedNear(m, xm, y1)) << "table " << t << " north";
  }
}

int OccupiedInAisles(const grid::OccupancyGrid& m) {
  int n = 0;
  for (int t = 0; t < 2; ++t)
    for (int cy = kY0[t] + kTopCells + 3; cy <= kY0[t + 1] - 3; ++cy)
      for (int cx = kX0 - 3; cx <= kX1 + 3; ++cx) n += m.IsOccupied(cx, cy);
  return n;
}

TEST(NavigationMapTest, ClosesTheTablesOverTheirLegsAndKeepsTheAislesOpen) {
  const Scene s = MakeScene(false);
  const auto nav = FinishNavigationMap(s.sonar, s.laser, s.path);
  ASSERT_TRUE(nav.ok()) << nav.error();
  EXPECT_EQ(nav->stats.tables, 3);
  ExpectTablesClosed(nav->map);
  // The aisles look like tables too (four legs at the corners of a rectangle): the exact
  // cover leaves them out, and the phantom arc across the first goes.
  EXPECT_EQ(OccupiedInAisles(nav->map), 0);
  EXPECT_GT(nav->stats.sonar_swept, 0);
  // Walls where the laser has them; the glass from the sonar; free space from the laser.
  EXPECT_TRUE(nav->map.IsOccupied(0, 80));
  EXPECT_FALSE(nav->map.IsOccupied(2, 80));  // the sonar's wall, a cell off, is the laser's
  EXPECT_TRUE(nav->map.IsOccupied(140, 158));
  EXPECT_TRUE(nav->map.IsFree(30, 30));
  // Under a top: unknown, nothing a sensor sees there.
  EXPECT_EQ(nav->map.State(86, kY0[1] + 12), grid::CellState::kUnknown);
  // The raw sonar map has the phantom, the laser map no tops: neither alone is the answer.
  EXPECT_GT(OccupiedInAisles(s.sonar), 10);
}

TEST(NavigationMapTest, ATableWithOneLegUnseenIsClosedToo) {
  const Scene s = MakeScene(true);
  const auto nav = FinishNavigationMap(s.sonar, s.laser, s.path);
  ASSERT_TRUE(nav.ok()) << nav.error();
  EXPECT_EQ(nav->stats.tables, 3);
  ExpectTablesClosed(nav->map);
  EXPECT_EQ(OccupiedInAisles(nav->map), 0);
  NavigationMapOptions strict;
  strict.allow_missing_leg = false;
  const auto without = FinishNavigationMap(s.sonar, s.laser, s.path, strict);
  ASSERT_TRUE(without.ok());
  EXPECT_EQ(without->stats.tables, 2);
}

// A sonar-only arc shorter than min_cluster_cells (0.45 m, away from everything the laser
// saw) is a stray echo and goes; a glass pane (2 m) stays.
TEST(NavigationMapTest, DropsShortStrayArcsAndKeepsGlass) {
  Scene s = MakeScene(false);
  for (int k = 0; k < 9; ++k) s.sonar.SetProbability(20 + k, 140 - k / 3, 0.99);  // x 1.0-1.4 m, y 6.9-7.0 m
  const auto nav = FinishNavigationMap(s.sonar, s.laser, s.path);
  ASSERT_TRUE(nav.ok()) << nav.error();
  for (int k = 0; k < 9; ++k) EXPECT_FALSE(nav->map.IsOccupied(20 + k, 140 - k / 3)) << k;
  EXPECT_TRUE(nav->map.IsOccupied(140, 158));
  NavigationMapOptions lax;
  lax.min_cluster_cells = 6;
  const auto kept = FinishNavigationMap(s.sonar, s.laser, s.path, lax);
  ASSERT_TRUE(kept.ok());
  EXPECT_TRUE(kept->map.IsOccupied(24, 139));
}

// Glass across a doorway the sonar heard only in part (0.4 m of a 1 m closed glass door in
// the west wall, fewer cells than min_cluster_cells) stays: the laser's wall runs on in line
// on both sides. The same short arc inside a 1.9 m corridor, met across its walls, goes.
TEST(NavigationMapTest, KeepsAShortArcClosingAWallOpening) {
  Scene s = MakeScene(false);
  for (int cy = 60; cy < 80; ++cy) {  // the doorway, y 3.0-4.0 m: the laser sees through
    for (int cx = 0; cx < 2; ++cx) s.laser.SetProbability(cx, cy, 0.01);
    s.sonar.SetProbability(2, cy, cy >= 66 && cy < 74 ? 0.99 : 0.2);
  }
  for (int cx = 100; cx < 200; ++cx)  // a wall at y 2.0 m, x 5-10 m: a corridor south of it
    for (int cy = 40; cy < 42; ++cy) s.laser.SetProbability(cx, cy, 0.99);
  for (int cx = 160; cx < 168; ++cx) s.sonar.SetProbability(cx, 20, 0.99);  // x 8.0-8.4 m, y 1.0 m
  const auto nav = FinishNavigationMap(s.sonar, s.laser, s.path);
  ASSERT_TRUE(nav.ok()) << nav.error();
  for (int cy = 66; cy < 74; ++cy) EXPECT_TRUE(nav->map.IsOccupied(2, cy)) << cy;
  for (int cx = 160; cx < 168; ++cx) EXPECT_FALSE(nav->map.IsOccupied(cx, 20)) << cx;
  EXPECT_EQ(nav->stats.sonar_in_openings, 8);
  NavigationMapOptions off;
  off.max_opening_m = 0.0;
  const auto dropped = FinishNavigationMap(s.sonar, s.laser, s.path, off);
  ASSERT_TRUE(dropped.ok());
  EXPECT_FALSE(dropped->map.IsOccupied(2, 70));
  EXPECT_EQ(dropped->stats.sonar_in_openings, 0);
}

TEST(NavigationMapTest, RefusesMapsOfDifferentGeometry) {
  const Scene s = MakeScene(false);
  const auto nav = FinishNavigationMap(s.sonar, testing_support::WalledRoom(100, 160), s.path);
  ASSERT_FALSE(nav.ok());
  EXPECT_NE(nav.error().find("same geometry"), std::string::npos) << nav.error();
}

}  // namespace
}  // namespace sonarfleet::mapping
