// Distance field against a brute-force Euclidean distance transform; unknown cells,
// the no-obstacle case, clamping, interpolation and the gradient near a wall.
#include "core/grid/distance_field.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <vector>

namespace sonarfleet::grid {
namespace {

GridGeometry Geometry(int w, int h, double res, geometry::Pose2 origin = {}) {
  GridGeometry g;
  g.resolution_m = res;
  g.origin = origin;
  g.width = w;
  g.height = h;
  return g;
}

// Brute force: metres from the centre of (cx, cy) to the nearest obstacle centre.
double BruteForce(const std::vector<Eigen::Vector2i>& obstacles, int cx, int cy, double res) {
  double best = std::numeric_limits<double>::infinity();
  for (const auto& o : obstacles) best = std::min(best, std::hypot(o.x() - cx, o.y() - cy));
  return best * res;
}

OccupancyGrid AllFree(const GridGeometry& g) {
  OccupancyGrid grid(g);
  for (int cy = 0; cy < g.height; ++cy)
    for (int cx = 0; cx < g.width; ++cx) grid.SetProbability(cx, cy, 0.01);
  return grid;
}

// cv::DIST_MASK_PRECISE is an exact Euclidean transform computed in float: distances up
// to ~2 m carry ~1e-7 relative rounding. 1e-4 m (1/500 of a cell) is far below any
// approximation a 3x3 / 5x5 chamfer mask would make (several % of the distance).
constexpr double kEdtTol = 1e-4;

TEST(DistanceFieldTest, MatchesBruteForceOnRandomGrid) {
  const double res = 0.05;
  const GridGeometry g = Geometry(37, 23, res, geometry::Pose2(-1.0, 0.5, 0.3));
  OccupancyGrid grid = AllFree(g);
  std::mt19937_64 rng(42);
  std::bernoulli_distribution occupied(0.04);
  std::vector<Eigen::Vector2i> obstacles;
  for (int cy = 0; cy < g.height; ++cy)
    for (int cx = 0; cx < g.width; ++cx)
      if (occupied(rng)) {
        grid.SetProbability(cx, cy, 0.99);
        obstacles.emplace_back(cx, cy);
      }
  ASSERT_GE(obstacles.size(), 10u);
  const DistanceField df(grid);
  ASSERT_EQ(df.image().rows, g.height);
  ASSERT_EQ(df.image().cols, g.width);
  double max_err = 0.0;
  for (int cy = 0; cy < g.height; ++cy)
    for (int cx = 0; cx < g.width; ++cx) {
      const double want = BruteForce(obstacles, cx, cy, res);
      const double got = df.AtCell(cx, cy);
      max_err = std::max(max_err, std::abs(got - want));
      EXPECT_NEAR(got, want, kEdtTol) << "cell " << cx << "," << cy;
      // At() at a cell centre is that cell's value (bilinear weights 1, 0, 0, 0).
      EXPECT_NEAR(df.At(g.CellCenter(cx, cy)), got, 1e-6);
    }
  RecordProperty("max_error_m", std::to_string(max_err));
}

TEST(DistanceFieldTest, UnknownCellsCountOnlyWhenAsked) {
  const double res = 0.1;
  const GridGeometry g = Geometry(20, 10, res);
  OccupancyGrid grid = AllFree(g);
  grid.SetLogOdds(0, 5, 0.f);    // unknown
  grid.SetProbability(19, 5, 0.99);  // occupied
  const DistanceField ignore_unknown(grid);
  const DistanceField unknown_blocks(grid, DistanceFieldOptions{true, 1e9});
  // Cell (4, 5): 15 cells from the wall, 4 cells from the unknown cell.
  EXPECT_NEAR(ignore_unknown.AtCell(4, 5), 15 * res, kEdtTol);
  EXPECT_NEAR(unknown_blocks.AtCell(4, 5), 4 * res, kEdtTol);
  EXPECT_NEAR(ignore_unknown.AtCell(0, 5), 19 * res, kEdtTol);
  EXPECT_NEAR(unknown_blocks.AtCell(0, 5), 0.0, kEdtTol);
}

TEST(DistanceFieldTest, NoObstacleGivesMaxDistance) {
  const GridGeometry g = Geometry(12, 9, 0.05);
  const OccupancyGrid free_grid = AllFree(g);
  const DistanceField unbounded(free_grid);
  const DistanceField bounded(free_grid, DistanceFieldOptions{false, 2.5});
  for (int cy = 0; cy < g.height; ++cy)
    for (int cx = 0; cx < g.width; ++cx) {
      EXPECT_FLOAT_EQ(unbounded.AtCell(cx, cy), 1e9f);
      EXPECT_FLOAT_EQ(bounded.AtCell(cx, cy), 2.5f);
    }
  // An all-unknown grid has no obstacle either, unless unknown counts as occupied.
  const OccupancyGrid unknown_grid(g);
  EXPECT_FLOAT_EQ(DistanceField(unknown_grid, DistanceFieldOptions{false, 3.0}).AtCell(5, 5), 3.0f);
  EXPECT_FLOAT_EQ(DistanceField(unknown_grid, DistanceFieldOptions{true, 3.0}).AtCell(5, 5), 0.0f);
}

TEST(DistanceFieldTest, MaxDistanceClampsWithObstacles) {
  const double res = 0.1;
  const GridGeometry g = Geometry(30, 3, res);
  OccupancyGrid grid = AllFree(g);
  grid.SetProbability(0, 1, 0.99);
  const DistanceField df(grid, DistanceFieldOptions{false, 1.0});
  EXPECT_NEAR(df.AtCell(5, 1), 0.5, kEdtTol);
  EXPECT_NEAR(df.AtCell(10, 1), 1.0, kEdtTol);
  EXPECT_FLOAT_EQ(df.AtCell(20, 1), 1.0f);
  EXPECT_FLOAT_EQ(df.AtCell(29, 0), 1.0f);
}

TEST(DistanceFieldTest, OutsideTheGridIsZero) {
  const GridGeometry g = Geometry(10, 10, 0.1, geometry::Pose2(1.0, 1.0, 0.0));
  const DistanceField df(AllFree(g), DistanceFieldOptions{false, 5.0});
  EXPECT_EQ(df.AtCell(-1, 0), 0.f);
  EXPECT_EQ(df.AtCell(10, 0), 0.f);
  EXPECT_EQ(df.At(Eigen::Vector2d(0.99, 1.5)), 0.0);
  EXPECT_EQ(df.At(Eigen::Vector2d(1.5, 2.01)), 0.0);
  // Inside, within half a cell of the border, the border cell's value is used.
  EXPECT_NEAR(df.At(Eigen::Vector2d(1.01, 1.01)), 5.0, 1e-6);
}

// A wall filling column `wall_cx` of a free grid.
OccupancyGrid WallGrid(const GridGeometry& g, int wall_cx) {
  OccupancyGrid grid = AllFree(g);
  for (int cy = 0; cy < g.height; ++cy) grid.SetProbability(wall_cx, cy, 0.99);
  return grid;
}

TEST(DistanceFieldTest, InterpolatesLinearlyAwayFromAWall) {
  // Next to a straight wall the distance is |x - x_wall|, exactly linear in x, so
  // bilinear interpolation reproduces it between cell centres.
  const double res = 0.05;
  const GridGeometry g = Geometry(40, 20, res);
  const DistanceField df(WallGrid(g, 5));
  const double wall_x = 5.5 * res;  // wall cell centres
  for (double x = 7.0 * res; x < 38.0 * res; x += 0.013) {
    EXPECT_NEAR(df.At(Eigen::Vector2d(x, 0.37)), x - wall_x, 1e-5) << "x " << x;
  }
}

TEST(DistanceFieldTest, GradientPointsAwayFromTheWall) {
  const double res = 0.05;
  for (double th : {0.0, 0.7, -2.2}) {
    const GridGeometry g = Geometry(40, 20, res, geometry::Pose2(0.5, -0.3, th));
    const DistanceField df(WallGrid(g, 5));
    // The grid's +x axis in the map frame: away from the wall on its +x side.
    const Eigen::Vector2d away = g.origin.rotation().col(0);
    for (int cx = 8; cx < 36; cx += 3) {
      for (double fy : {2.3, 9.5, 16.8}) {
        const Eigen::Vector2d p = g.origin * Eigen::Vector2d((cx + 0.3) * res, fy * res);
        const Eigen::Vector2d grad = df.Gradient(p);
        // Central differences of an exactly linear function: exact up to float rounding.
        EXPECT_NEAR((grad - away).norm(), 0.0, 1e-4) << "theta " << th << " cx " << cx << " grad "
                                                      << grad.transpose();
      }
    }
    // On the other side of the wall the gradient points the other way.
    const Eigen::Vector2d q = g.origin * Eigen::Vector2d(2.5 * res, 10.0 * res);
    EXPECT_NEAR((df.Gradient(q) + away).norm(), 0.0, 1e-4) << "theta " << th;
  }
}

TEST(DistanceFieldTest, GradientIsZeroWithoutObstacles) {
  const GridGeometry g = Geometry(10, 10, 0.1);
  const DistanceField df(AllFree(g), DistanceFieldOptions{false, 3.0});
  EXPECT_EQ(df.Gradient(Eigen::Vector2d(0.5, 0.5)), Eigen::Vector2d::Zero());
}

}  // namespace
}  // namespace sonarfleet::grid
