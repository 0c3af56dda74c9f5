// Ray casting on walls (distance-field sphere tracing), thin segments and discs.
#include "core/sensors/range_scene.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace sonarfleet::sensors {
namespace {

constexpr double kRes = 0.05;

// A 6 m x 4 m room (walls on the border cells) with an extra full-height wall in column
// 60, whose left face is at x = 60 * kRes = 3.0 m.
grid::OccupancyGrid Room(bool middle_wall = true, geometry::Pose2 origin = {}) {
  grid::GridGeometry g;
  g.resolution_m = kRes;
  g.origin = origin;
  g.width = 120;
  g.height = 80;
  grid::OccupancyGrid occ(g);
  for (int cy = 0; cy < g.height; ++cy)
    for (int cx = 0; cx < g.width; ++cx) {
      const bool wall = cx == 0 || cy == 0 || cx == g.width - 1 || cy == g.height - 1 || (middle_wall && cx == 60);
      occ.SetProbability(cx, cy, wall ? 0.99 : 0.01);
    }
  return occ;
}

RangeScene Scene(std::vector<Segment> segments = {}) { return RangeScene(grid::DistanceField(Room()), std::move(segments)); }

// Hit ranges on a wall face: the field is exactly linear near a straight wall, so the
// only error is the sphere tracer's last step (at least 0.3 cell): within half a cell.
constexpr double kWallTol = 0.5 * kRes;

TEST(RangeSceneTest, PerpendicularWallAtKnownRange) {
  const RangeScene scene = Scene();
  const RayHit h = scene.Cast({1.0, 2.0}, 0.0, 10.0, SensorKind::kLaser);
  ASSERT_TRUE(h.hit);
  EXPECT_NEAR(h.range_m, 2.0, kWallTol);
  EXPECT_GE(h.range_m, 2.0 - 1e-9);  // never reported in front of the surface
  EXPECT_NEAR((h.normal - Eigen::Vector2d(-1, 0)).norm(), 0.0, 1e-3);
  // The same wall seen by a sonar: walls are visible to every sensor.
  const RayHit s = scene.Cast({1.0, 2.0}, 0.0, 10.0, SensorKind::kSonar);
  ASSERT_TRUE(s.hit);
  EXPECT_NEAR(s.range_m, h.range_m, 1e-12);
}

TEST(RangeSceneTest, ObliqueRaysAndOtherWalls) {
  const RangeScene scene = Scene();
  const Eigen::Vector2d o(1.0, 2.0);
  for (double a : {0.3, -0.5, 0.7}) {  // all reach x = 3 before y = 0.05 or 3.95
    const RayHit h = scene.Cast(o, a, 10.0, SensorKind::kLaser);
    ASSERT_TRUE(h.hit) << a;
    EXPECT_NEAR(h.range_m, 2.0 / std::cos(a), kWallTol) << "angle " << a;
    EXPECT_NEAR((h.normal - Eigen::Vector2d(-1, 0)).norm(), 0.0, 1e-3) << "angle " << a;
  }
  // Left border wall: face at x = 0.05; top border wall: face at y = 3.95.
  const RayHit left = scene.Cast(o, M_PI, 10.0, SensorKind::kLaser);
  ASSERT_TRUE(left.hit);
  EXPECT_NEAR(left.range_m, 0.95, kWallTol);
  EXPECT_NEAR((left.normal - Eigen::Vector2d(1, 0)).norm(), 0.0, 1e-3);
  const RayHit up = scene.Cast(o, M_PI / 2, 10.0, SensorKind::kLaser);
  ASSERT_TRUE(up.hit);
  EXPECT_NEAR(up.range_m, 1.95, kWallTol);
  EXPECT_NEAR((up.normal - Eigen::Vector2d(0, -1)).norm(), 0.0, 1e-3);
}

TEST(RangeSceneTest, RotatedMapGivesTheSameRanges) {
  // The same room placed with a rotated, offset origin: ranges are frame independent.
  const geometry::Pose2 origin(2.0, -1.0, 0.6);
  const RangeScene scene(grid::DistanceField(Room(true, origin)), {});
  const Eigen::Vector2d o = origin * Eigen::Vector2d(1.0, 2.0);
  for (double a : {0.0, 0.4}) {
    const RayHit h = scene.Cast(o, origin.theta + a, 10.0, SensorKind::kLaser);
    ASSERT_TRUE(h.hit);
    EXPECT_NEAR(h.range_m, 2.0 / std::cos(a), kWallTol);
    const Eigen::Vector2d want = origin.rotation() * Eigen::Vector2d(-1, 0);
    EXPECT_NEAR((h.normal - want).norm(), 0.0, 1e-3);
  }
}

TEST(RangeSceneTest, NothingWithinMaxRange) {
  const RangeScene scene = Scene();
  EXPECT_FALSE(scene.Cast({1.0, 2.0}, 0.0, 1.9, SensorKind::kLaser).hit);
  EXPECT_TRUE(scene.Cast({1.0, 2.0}, 0.0, 2.1, SensorKind::kLaser).hit);
}

TEST(RangeSceneTest, SegmentsAreSeenBySonarAndOnlyLaserVisibleOnesByLaser) {
  Segment glass;  // vertical pane at x = 1.5 for y in [1.8, 3], invisible to the laser
  glass.a = {1.5, 1.8};
  glass.b = {1.5, 3.0};
  glass.laser_visible = false;
  Segment board;  // visible to both, at x = 2.5 for y in [0.5, 1.5]
  board.a = {2.5, 1.5};
  board.b = {2.5, 0.5};
  board.laser_visible = true;
  const RangeScene scene = Scene({glass, board});
  const Eigen::Vector2d o(1.0, 2.0);
  const RayHit sonar = scene.Cast(o, 0.0, 10.0, SensorKind::kSonar);
  ASSERT_TRUE(sonar.hit);
  EXPECT_NEAR(sonar.range_m, 0.5, 1e-12);  // analytic intersection
  EXPECT_NEAR((sonar.normal - Eigen::Vector2d(-1, 0)).norm(), 0.0, 1e-12);
  const RayHit laser = scene.Cast(o, 0.0, 10.0, SensorKind::kLaser);
  ASSERT_TRUE(laser.hit);
  EXPECT_NEAR(laser.range_m, 2.0, kWallTol);  // through the glass to the wall
  // Towards (2.5, 1.0): the board is nearer than the wall for both sensors.
  const double a = std::atan2(1.0 - 2.0, 2.5 - 1.0);
  for (SensorKind k : {SensorKind::kLaser, SensorKind::kSonar}) {
    const RayHit h = scene.Cast(o, a, 10.0, k);
    ASSERT_TRUE(h.hit);
    EXPECT_NEAR(h.range_m, std::hypot(1.5, 1.0), 1e-12);
    // The normal faces the ray whichever way the segment was drawn.
    EXPECT_NEAR((h.normal - Eigen::Vector2d(-1, 0)).norm(), 0.0, 1e-12);
  }
  // Just past the end of the glass pane (y = 3.0): the sonar sees the top wall (y = 3.95).
  const double past = std::atan2(3.05 - 2.0, 0.5);
  const RayHit miss = scene.Cast(o, past, 10.0, SensorKind::kSonar);
  ASSERT_TRUE(miss.hit);
  EXPECT_NEAR(miss.range_m, 1.95 / std::sin(past), kWallTol);
  EXPECT_NEAR((miss.normal - Eigen::Vector2d(0, -1)).norm(), 0.0, 1e-3);
  // Behind the origin and beyond max range: ignored.
  EXPECT_NEAR(scene.Cast({1.7, 2.0}, 0.0, 10.0, SensorKind::kSonar).range_m, 1.3, kWallTol);
  EXPECT_FALSE(scene.Cast(o, 0.0, 0.4, SensorKind::kSonar).hit);
}

TEST(RangeSceneTest, SegmentNormalFacesTheRayFromEitherSide) {
  Segment s;
  s.a = {2.0, 1.0};
  s.b = {2.0, 3.0};
  const RangeScene scene = Scene({s});
  const RayHit from_left = scene.Cast({1.0, 2.0}, 0.0, 10.0, SensorKind::kSonar);
  const RayHit from_right = scene.Cast({2.5, 2.0}, M_PI, 10.0, SensorKind::kSonar);
  ASSERT_TRUE(from_left.hit);
  ASSERT_TRUE(from_right.hit);
  EXPECT_NEAR(from_left.range_m, 1.0, 1e-12);
  EXPECT_NEAR(from_right.range_m, 0.5, 1e-12);
  EXPECT_NEAR((from_left.normal - Eigen::Vector2d(-1, 0)).norm(), 0.0, 1e-12);
  EXPECT_NEAR((from_right.normal - Eigen::Vector2d(1, 0)).norm(), 0.0, 1e-12);
}

TEST(RangeSceneTest, DiscsAndIgnoredId) {
  RangeScene scene = Scene();
  Disc other{Eigen::Vector2d(1.8, 2.0), 0.2, 3};
  Disc self{Eigen::Vector2d(1.0, 2.0), 0.17, 7};  // the sensing robot, around the origin
  Disc offset{Eigen::Vector2d(2.5, 2.3), 0.5, 4};
  scene.SetDiscs({other, self, offset});
  ASSERT_EQ(scene.discs().size(), 3u);
  const Eigen::Vector2d o(1.0, 2.0);
  const RayHit h = scene.Cast(o, 0.0, 10.0, SensorKind::kLaser, 7);
  ASSERT_TRUE(h.hit);
  EXPECT_NEAR(h.range_m, 0.6, 1e-12);
  EXPECT_NEAR((h.normal - Eigen::Vector2d(-1, 0)).norm(), 0.0, 1e-12);
  // Ignoring disc 3 reveals disc 4: the ray y = 2 meets the circle (x-2.5)^2 + 0.09 = 0.25
  // at x = 2.5 - 0.4, normal (-0.4, -0.3) / 0.5.
  const RayHit h4 = scene.Cast(o, 0.0, 10.0, SensorKind::kSonar, 3);
  ASSERT_TRUE(h4.hit);
  EXPECT_NEAR(h4.range_m, 1.1, 1e-12);
  EXPECT_NEAR((h4.normal - Eigen::Vector2d(-0.8, -0.6)).norm(), 0.0, 1e-12);
  // The origin inside its own disc does not block, even when not ignored.
  const RayHit back = scene.Cast(o, M_PI, 10.0, SensorKind::kLaser, -1);
  ASSERT_TRUE(back.hit);
  EXPECT_NEAR(back.range_m, 0.95, kWallTol);
  // A disc behind the ray is not seen.
  scene.SetDiscs({Disc{Eigen::Vector2d(0.5, 2.0), 0.2, 1}});
  EXPECT_NEAR(scene.Cast(o, 0.0, 10.0, SensorKind::kLaser).range_m, 2.0, kWallTol);
}

TEST(RangeSceneTest, SphereTracingNeverReportsEarlyAndIsLateByLessThanItsMinimumStep) {
  // Reference: march the same field in steps of 0.005 cell; the surface is where the
  // interpolated distance drops to half a cell. Sphere tracing may only be late, by less
  // than its minimum step (0.3 cell) plus the reference's step; it may legitimately skip
  // a grazing chord shorter than that step, so those rays are left out.
  grid::OccupancyGrid occ = Room(false);
  std::mt19937_64 rng(11);
  std::bernoulli_distribution clutter(0.03);
  for (int cy = 1; cy < occ.height() - 1; ++cy)
    for (int cx = 1; cx < occ.width() - 1; ++cx)
      if (clutter(rng)) occ.SetProbability(cx, cy, 0.99);
  const RangeScene scene(grid::DistanceField(occ), {});
  const grid::DistanceField& f = scene.walls();
  std::uniform_real_distribution<double> ux(0.2, 5.8), uy(0.2, 3.8), ua(-M_PI, M_PI);
  const double surface = 0.5 * kRes, fine = 0.005 * kRes;
  int checked = 0;
  for (int i = 0; i < 2000; ++i) {
    const Eigen::Vector2d o(ux(rng), uy(rng));
    if (f.At(o) <= surface) continue;
    const double a = ua(rng);
    const Eigen::Vector2d d(std::cos(a), std::sin(a));
    double t = 0.0;
    while (t < 8.0 && f.At(o + t * d) > surface) t += fine;
    double exit = t;
    while (exit < t + kRes && f.At(o + exit * d) <= surface) exit += fine;
    const RayHit h = scene.Cast(o, a, 8.0, SensorKind::kLaser);
    ASSERT_TRUE(h.hit);
    EXPECT_GE(h.range_m, t - fine) << "ray " << i;
    if (exit - t >= 0.3 * kRes + 2 * fine) {
      ++checked;
      EXPECT_LE(h.range_m, t + 0.3 * kRes + fine) << "ray " << i << " angle " << a;
    }
  }
  EXPECT_GT(checked, 1300);
}

TEST(RangeSceneTest, RayLeavingThroughAnOpenMapEdgeIsNotReportedBeyondIt) {
  // A map without a wall on its +x and +y borders. DistanceField::At() is 0 outside the
  // grid ("outside counts as an obstacle"), so a ray leaving the map must either hit the
  // edge itself or see nothing; a hit beyond the edge is a surface that does not exist.
  grid::GridGeometry g;
  g.resolution_m = kRes;
  g.width = 120;  // 6 m
  g.height = 80;  // 4 m
  grid::OccupancyGrid occ(g);
  for (int cy = 0; cy < g.height; ++cy)
    for (int cx = 0; cx < g.width; ++cx) occ.SetProbability(cx, cy, (cx == 0 || cy == 0) ? 0.99 : 0.01);
  const RangeScene scene(grid::DistanceField(occ), {});
  const Eigen::Vector2d o(3.0, 2.0);
  struct Ray {
    double angle;
    double edge_m;  // distance to the open edge (x = 6 or y = 4) along the ray
  };
  for (const Ray& r : {Ray{0.0, 3.0}, Ray{M_PI / 2, 2.0}, Ray{0.5, 3.0 / std::cos(0.5)}}) {
    const RayHit h = scene.Cast(o, r.angle, 20.0, SensorKind::kLaser);
    if (h.hit) {
      EXPECT_LE(h.range_m, r.edge_m + kWallTol) << "angle " << r.angle;
    }
  }
}

}  // namespace
}  // namespace sonarfleet::sensors
