#include "core/calibration/wall_map.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace sonarfleet::calibration {
namespace {

Line2 Wall(double nx, double ny, double d, double s0, double s1, int inliers) {
  Line2 l;
  l.normal = Eigen::Vector2d(nx, ny).normalized();
  l.offset_m = d;
  const Eigen::Vector2d dir(-l.normal.y(), l.normal.x());
  l.a = d * l.normal + s0 * dir;
  l.b = d * l.normal + s1 * dir;
  l.num_inliers = inliers;
  return l;
}

TEST(WallMapTest, FusesNoisyViewsOfEachWallAndDropsRareOnes) {
  std::mt19937_64 rng(4);
  std::normal_distribution<double> n(0.0, 1.0);
  std::vector<std::vector<Line2>> scans;
  for (int k = 0; k < 40; ++k) {
    std::vector<Line2> lines;
    // x = 3 seen in pieces, sometimes with the normal flipped (as a frame on the other side
    // would give it); y = 2 always.
    const double d = 3.0 + 0.01 * n(rng);
    lines.push_back(k % 3 == 0 ? Wall(-1, 0.002 * n(rng), -d, -1.0 + 0.05 * k, 0.5, 100)
                               : Wall(1, 0.002 * n(rng), d, -1.5, 0.02 * k, 100));
    lines.push_back(Wall(0.002 * n(rng), 1, 2.0 + 0.01 * n(rng), -2.0, 2.0, 200));
    if (k < 3) lines.push_back(Wall(0.7, 0.7, 1.0, -0.5, 0.5, 50));  // seen in 3 scans only
    scans.push_back(lines);
  }
  const std::vector<Line2> walls = FuseWalls(scans, {});
  ASSERT_EQ(walls.size(), 2u);
  EXPECT_GT(std::abs(walls[0].normal.y()), 0.9999);  // most support first
  EXPECT_NEAR(std::abs(walls[0].offset_m), 2.0, 0.005);
  EXPECT_NEAR(std::abs(walls[1].offset_m), 3.0, 0.005);
  EXPECT_NEAR(walls[0].num_inliers, 40 * 200, 1);
  // The extent is the union of what every scan saw.
  EXPECT_NEAR(walls[1].length(), 2.5, 0.05);  // y from -1.5 (unflipped views) to 1.0 (flipped ones)
}

TEST(WallMapTest, ParallelWallsApartStaySeparate) {
  std::vector<std::vector<Line2>> scans(10, {Wall(0, 1, 2.0, -1, 1, 100), Wall(0, 1, 2.2, -1, 1, 100)});
  EXPECT_EQ(FuseWalls(scans, {}).size(), 2u);
  EXPECT_TRUE(FuseWalls({}, {}).empty());
}

}  // namespace
}  // namespace sonarfleet::calibration
