// Grid traversal: axis-aligned, diagonal and steep segments visit a connected chain of
// cells from the start cell to the end cell, each once; early stop.
#include "core/grid/ray_trace.h"

#include <gtest/gtest.h>

#include <set>
#include <vector>

namespace sonarfleet::grid {
namespace {

GridGeometry Geometry() {
  GridGeometry g;
  g.resolution_m = 0.1;
  g.origin = {-1.0, -1.0, 0.0};
  g.width = g.height = 20;
  return g;
}

std::vector<Eigen::Vector2i> Trace(const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  std::vector<Eigen::Vector2i> cells;
  TraceCells(Geometry(), a, b, [&](int cx, int cy) {
    cells.emplace_back(cx, cy);
    return true;
  });
  return cells;
}

TEST(RayTraceTest, AxisAlignedSegment) {
  const auto cells = Trace({-0.95, 0.05}, {-0.45, 0.05});
  ASSERT_EQ(cells.size(), 6u);
  for (int k = 0; k < 6; ++k) EXPECT_EQ(cells[k], Eigen::Vector2i(k, 10));
}

TEST(RayTraceTest, ChainsAreConnectedAndEndAtTheEndCell) {
  const GridGeometry g = Geometry();
  const std::vector<std::pair<Eigen::Vector2d, Eigen::Vector2d>> segments = {
      {{0.03, 0.07}, {0.71, 0.33}}, {{0.03, 0.07}, {-0.61, -0.83}}, {{0.55, 0.55}, {0.52, -0.9}},
      {{0.12, 0.12}, {0.12, 0.12}}};
  for (const auto& [a, b] : segments) {
    const auto cells = Trace(a, b);
    ASSERT_FALSE(cells.empty());
    EXPECT_EQ(cells.front(), g.WorldToCell(a));
    EXPECT_EQ(cells.back(), g.WorldToCell(b));
    std::set<std::pair<int, int>> unique;
    for (size_t k = 0; k < cells.size(); ++k) {
      unique.insert({cells[k].x(), cells[k].y()});
      if (k > 0) {
        EXPECT_EQ((cells[k] - cells[k - 1]).cwiseAbs().sum(), 1) << "step " << k;
      }
    }
    EXPECT_EQ(unique.size(), cells.size());
    // A 4-connected chain from a to b has exactly |dx| + |dy| + 1 cells.
    const Eigen::Vector2i d = (g.WorldToCell(b) - g.WorldToCell(a)).cwiseAbs();
    EXPECT_EQ(static_cast<int>(cells.size()), d.x() + d.y() + 1);
  }
}

TEST(RayTraceTest, StopsWhenVisitSaysSo) {
  int visited = 0;
  TraceCells(Geometry(), {-0.95, 0.05}, {0.95, 0.05}, [&](int, int) { return ++visited < 3; });
  EXPECT_EQ(visited, 3);
}

}  // namespace
}  // namespace sonarfleet::grid
