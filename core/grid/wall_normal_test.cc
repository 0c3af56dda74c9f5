// Wall normals from neighbouring wall cells: straight walls in both axes and at 45 deg,
// and no normal for isolated cells or corners.
#include "core/grid/wall_normal.h"

#include <gtest/gtest.h>

#include <cmath>
#include <set>

namespace sonarfleet::grid {
namespace {

std::optional<Eigen::Vector2d> Normal(const std::set<std::pair<int, int>>& cells, int cx, int cy) {
  return LocalWallNormal([&](int x, int y) { return cells.count({x, y}) > 0; }, cx, cy, 2);
}

TEST(WallNormalTest, StraightWalls) {
  std::set<std::pair<int, int>> horizontal, vertical, diagonal;
  for (int k = -5; k <= 5; ++k) {
    horizontal.insert({k, 0});
    vertical.insert({3, k});
    diagonal.insert({k, k});
  }
  const auto h = Normal(horizontal, 0, 0), v = Normal(vertical, 3, 0), d = Normal(diagonal, 0, 0);
  ASSERT_TRUE(h && v && d);
  EXPECT_NEAR(std::abs(h->y()), 1.0, 1e-9);
  EXPECT_NEAR(std::abs(v->x()), 1.0, 1e-9);
  EXPECT_NEAR(std::abs(d->dot(Eigen::Vector2d(1, -1).normalized())), 1.0, 1e-9);
}

TEST(WallNormalTest, NoNormalForBlobsAndCorners) {
  EXPECT_FALSE(Normal({{0, 0}, {1, 0}}, 0, 0));  // too few cells
  std::set<std::pair<int, int>> corner;
  for (int k = 0; k <= 2; ++k) corner.insert({k, 0}), corner.insert({0, k});
  corner.insert({-1, 0}), corner.insert({-2, 0}), corner.insert({0, -1}), corner.insert({0, -2});
  EXPECT_FALSE(Normal(corner, 0, 0));  // a cross: no dominant direction
  std::set<std::pair<int, int>> blob;
  for (int x = -1; x <= 1; ++x)
    for (int y = -1; y <= 1; ++y) blob.insert({x, y});
  EXPECT_FALSE(Normal(blob, 0, 0));
}

}  // namespace
}  // namespace sonarfleet::grid
