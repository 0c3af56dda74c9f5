// Placement of a grid in the map frame: cell indexing, WorldToGrid / WorldToCell /
// CellCenter with offset and rotated origins.
#include "core/grid/grid_geometry.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace sonarfleet::grid {
namespace {

GridGeometry Make(double res, geometry::Pose2 origin, int w, int h) {
  GridGeometry g;
  g.resolution_m = res;
  g.origin = origin;
  g.width = w;
  g.height = h;
  return g;
}

TEST(GridGeometryTest, SizesAndRowMajorIndex) {
  const GridGeometry g = Make(0.1, {}, 7, 4);
  EXPECT_EQ(g.num_cells(), 28);
  EXPECT_DOUBLE_EQ(g.width_m(), 0.7);
  EXPECT_DOUBLE_EQ(g.height_m(), 0.4);
  EXPECT_EQ(g.Index(0, 0), 0);
  EXPECT_EQ(g.Index(6, 0), 6);
  EXPECT_EQ(g.Index(0, 1), 7);
  EXPECT_EQ(g.Index(6, 3), 27);
  EXPECT_TRUE(g.Contains(0, 0));
  EXPECT_TRUE(g.Contains(6, 3));
  EXPECT_FALSE(g.Contains(7, 0));
  EXPECT_FALSE(g.Contains(0, 4));
  EXPECT_FALSE(g.Contains(-1, 0));
  EXPECT_FALSE(g.Contains(Eigen::Vector2i(0, -1)));
}

TEST(GridGeometryTest, OffsetOriginCellCenterAndBack) {
  const GridGeometry g = Make(0.05, geometry::Pose2(-1.0, 2.0, 0.0), 40, 30);
  const Eigen::Vector2d c = g.CellCenter(3, 5);
  EXPECT_NEAR(c.x(), -1.0 + 3.5 * 0.05, 1e-12);
  EXPECT_NEAR(c.y(), 2.0 + 5.5 * 0.05, 1e-12);
  EXPECT_EQ(g.WorldToCell(c), Eigen::Vector2i(3, 5));
  // The origin is the lower-left corner of cell (0, 0).
  EXPECT_EQ(g.WorldToCell(Eigen::Vector2d(-1.0 + 1e-9, 2.0 + 1e-9)), Eigen::Vector2i(0, 0));
  // Just left of / below the origin is cell -1 (floor, not truncation towards 0).
  EXPECT_EQ(g.WorldToCell(Eigen::Vector2d(-1.0 - 0.01, 2.0 + 0.01)), Eigen::Vector2i(-1, 0));
  EXPECT_EQ(g.WorldToCell(Eigen::Vector2d(-1.0 + 0.01, 2.0 - 0.01)), Eigen::Vector2i(0, -1));
  EXPECT_FALSE(g.Contains(g.WorldToCell(Eigen::Vector2d(-1.01, 2.01))));
}

TEST(GridGeometryTest, RotatedOriginKnownValues) {
  // Grid rotated by 90 deg: grid +x points along map +y, grid +y along map -x.
  const GridGeometry g = Make(0.1, geometry::Pose2(1.0, 1.0, M_PI / 2), 10, 10);
  const Eigen::Vector2d c = g.CellCenter(2, 0);
  EXPECT_NEAR(c.x(), 1.0 - 0.05, 1e-12);
  EXPECT_NEAR(c.y(), 1.0 + 0.25, 1e-12);
  const Eigen::Vector2d q = g.WorldToGrid(Eigen::Vector2d(1.0, 1.5));
  EXPECT_NEAR(q.x(), 5.0, 1e-12);
  EXPECT_NEAR(q.y(), 0.0, 1e-12);
  EXPECT_EQ(g.WorldToCell(Eigen::Vector2d(0.75, 1.32)), Eigen::Vector2i(3, 2));
  // A point to the map's +x of the origin lies at negative grid y: outside.
  EXPECT_EQ(g.WorldToCell(Eigen::Vector2d(1.05, 1.05)).y(), -1);
}

TEST(GridGeometryTest, RotatedOffsetOriginRoundTripsEveryCell) {
  const double th = 30.0 * M_PI / 180.0;
  const GridGeometry g = Make(0.2, geometry::Pose2(3.0, -2.0, th), 17, 11);
  for (int cy = 0; cy < g.height; ++cy) {
    for (int cx = 0; cx < g.width; ++cx) {
      const Eigen::Vector2d c = g.CellCenter(cx, cy);
      // Independent formula: origin + R(th) * ((cx + 0.5) res, (cy + 0.5) res).
      const double gx = (cx + 0.5) * 0.2, gy = (cy + 0.5) * 0.2;
      ASSERT_NEAR(c.x(), 3.0 + std::cos(th) * gx - std::sin(th) * gy, 1e-12);
      ASSERT_NEAR(c.y(), -2.0 + std::sin(th) * gx + std::cos(th) * gy, 1e-12);
      ASSERT_EQ(g.WorldToCell(c), Eigen::Vector2i(cx, cy));
      const Eigen::Vector2d q = g.WorldToGrid(c);
      ASSERT_NEAR(q.x(), cx + 0.5, 1e-9);
      ASSERT_NEAR(q.y(), cy + 0.5, 1e-9);
    }
  }
}

TEST(GridGeometryTest, PointsAnywhereInACellMapToThatCell) {
  const GridGeometry g = Make(0.05, geometry::Pose2(0.3, 0.7, -2.0), 50, 50);
  std::mt19937_64 rng(3);
  std::uniform_int_distribution<int> cell(0, 49);
  // Stay 1e-6 of a cell away from the edges: WorldToGrid rounds at ~1e-15 m.
  std::uniform_real_distribution<double> frac(1e-6, 1.0 - 1e-6);
  for (int i = 0; i < 5000; ++i) {
    const int cx = cell(rng), cy = cell(rng);
    const Eigen::Vector2d local((cx + frac(rng)) * 0.05, (cy + frac(rng)) * 0.05);
    const Eigen::Vector2d p = g.origin * local;
    ASSERT_EQ(g.WorldToCell(p), Eigen::Vector2i(cx, cy)) << p.transpose();
  }
}

TEST(GridGeometryTest, Equality) {
  const GridGeometry a = Make(0.05, geometry::Pose2(1, 2, 0.1), 3, 4);
  GridGeometry b = a;
  EXPECT_TRUE(a == b);
  b.origin.theta = 0.2;
  EXPECT_FALSE(a == b);
  b = a;
  b.height = 5;
  EXPECT_FALSE(a == b);
  b = a;
  b.resolution_m = 0.1;
  EXPECT_FALSE(a == b);
}

}  // namespace
}  // namespace sonarfleet::grid
