// Laser mapping by ray casting: returns become occupied, the cells before them free,
// beams without a return clear only; and a simulated laser in a walled room gives the
// room's walls (checked with CompareMaps).
#include "core/mapping/laser_mapper.h"

#include <gtest/gtest.h>

#include <cmath>

#include "core/common/testing/test_grids.h"
#include "core/mapping/map_comparison.h"
#include "core/sensors/laser_model.h"

namespace sonarfleet::mapping {
namespace {

grid::GridGeometry Geometry() { return testing_support::FreeGrid(100, 100, 0.05).geometry(); }

sensors::LaserScan FourBeams(double range) {
  sensors::LaserScan scan;
  scan.angle_min_rad = 0.0;
  scan.angle_increment_rad = M_PI / 2;
  scan.range_min_m = 0.02;
  scan.range_max_m = 4.0;
  scan.ranges = {static_cast<float>(range), static_cast<float>(range), 5.0f, static_cast<float>(range)};  // 180 deg: no return
  return scan;
}

TEST(LaserMapperTest, ReturnsOccupiedBeforeThemFreeNoReturnClearsOnly) {
  LaserMapperOptions o;
  o.no_return_clearing_range_m = 1.5;
  LaserMapper mapper(Geometry(), o);
  const geometry::Pose2 robot(2.525, 2.525, 0.0);  // on a cell centre
  for (int k = 0; k < 3; ++k) mapper.Integrate(FourBeams(1.0), robot);
  const auto& m = mapper.map();
  EXPECT_NEAR(m.LogOdds(70, 50), 3 * o.occupied_log_odds, 1e-5);  // +x at 1 m
  EXPECT_NEAR(m.LogOdds(50, 70), 3 * o.occupied_log_odds, 1e-5);  // +y
  EXPECT_NEAR(m.LogOdds(50, 30), 3 * o.occupied_log_odds, 1e-5);  // -y
  EXPECT_NEAR(m.LogOdds(60, 50), 3 * o.free_log_odds, 1e-5);
  EXPECT_NEAR(m.LogOdds(22, 50), 3 * o.free_log_odds, 1e-5);  // -x: cleared up to 1.5 m (cell 20)...
  EXPECT_EQ(m.LogOdds(18, 50), 0.f);                           // ...not beyond
  EXPECT_LE(m.LogOdds(20, 50), 0.f);                           // no obstacle where it ended
  EXPECT_EQ(mapper.stats().returns, 9);
  EXPECT_EQ(mapper.stats().no_returns, 3);
}

// A wall along y = 3.025 (the middle of cell row 60) seen face-on, then by beams that meet
// it at 12-40 deg from a robot 0.825 m from it (as when it turns on the spot there): the grazing beams run through the
// wall's own cells before they end and, allowed to clear them, erase part of the wall.
TEST(LaserMapperTest, GrazingBeamsDoNotEraseTheWallTheyEndOn) {
  auto run = [](double keep_cells) {
    LaserMapperOptions o;
    o.grazing_keep_cells = keep_cells;
    LaserMapper mapper(Geometry(), o);
    sensors::LaserScan up;
    up.angle_min_rad = M_PI / 2;
    up.angle_increment_rad = 0.0;
    up.range_min_m = 0.02;
    up.range_max_m = 4.0;
    up.ranges = {1.025f};
    for (double x = 1.0; x <= 4.0; x += 0.05) mapper.Integrate(up, geometry::Pose2(x + 0.025, 2.0, 0.0));
    sensors::LaserScan grazing = up;
    grazing.angle_min_rad = 12.0 * M_PI / 180.0;
    grazing.angle_increment_rad = 0.25 * M_PI / 180.0;
    grazing.ranges.clear();
    for (double a = grazing.angle_min_rad; a <= 40.0 * M_PI / 180.0; a += grazing.angle_increment_rad)
      grazing.ranges.push_back(static_cast<float>(0.825 / std::sin(a)));  // from y = 2.2 to the wall
    for (int k = 0; k < 10; ++k) mapper.Integrate(grazing, geometry::Pose2(0.5, 2.2, 0.0));
    int occupied = 0, cells = 0;
    for (int cx = 30; cx < 80; ++cx, ++cells) occupied += mapper.map().LogOdds(cx, 60) > 0.f;  // x 1.5-4
    return std::pair(occupied, cells);
  };
  const auto [kept, cells] = run(1.5);
  EXPECT_EQ(kept, cells) << "the whole wall stays";
  const auto [erased, all] = run(0.0);
  EXPECT_LE(erased, all - 3) << "without the margin the grazing beams erase part of it (4 of 50 cells)";
  // Face-on beams still clear everything but their last cell.
  LaserMapper mapper(Geometry(), LaserMapperOptions{});
  mapper.Integrate(FourBeams(1.0), geometry::Pose2(2.525, 2.525, 0.0));
  EXPECT_LT(mapper.map().LogOdds(69, 50), 0.f);
}

TEST(LaserMapperTest, MountAndTrajectoryPlaceTheScan) {
  LaserMapper mapper(Geometry(), {});
  sensors::LaserScan scan = FourBeams(1.0);
  scan.mount = {0.1, 0.0, 0.0};
  scan.utime = 500000;
  TrajectoryOptions to;
  to.max_gap_s = 2.0;
  const Trajectory t({{0, {2.025, 2.525, 0.0}}, {1000000, {3.025, 2.525, 0.0}}}, to);
  mapper.Integrate(scan, t);  // robot at x = 2.525, laser at 2.625: +x return at 3.625
  EXPECT_GT(mapper.map().StateAt({3.625, 2.525}) == grid::CellState::kOccupied, 0);
  scan.utime = 9000000;
  mapper.Integrate(scan, t);
  EXPECT_EQ(mapper.stats().no_pose, 1);
  scan.ranges[0] = std::nanf("");
  mapper.Integrate(scan, geometry::Pose2(2.525, 2.525, 0.0));
  EXPECT_EQ(mapper.stats().invalid, 1);
}

TEST(LaserMapperTest, SimulatedLaserInAWalledRoomFindsTheWalls) {
  const grid::OccupancyGrid room = testing_support::WalledRoom(80, 60, 2, 0.05);  // 4 x 3 m
  const sensors::RangeScene scene(grid::DistanceField(room), {});
  const auto laser = *sensors::LaserPreset("urg-04lx");
  std::mt19937_64 rng(3);
  LaserMapper mapper(room.geometry(), {});
  std::vector<Eigen::Vector2d> positions;
  for (int k = 0; k < 40; ++k) {
    const geometry::Pose2 pose(1.0 + 0.05 * k, 1.5, 0.3 * k);
    sensors::LaserScan scan;
    scan.angle_min_rad = laser.angle_min_rad;
    scan.angle_increment_rad = laser.angle_increment_rad;
    scan.range_min_m = laser.range_min_m;
    scan.range_max_m = laser.range_max_m;
    scan.ranges = sensors::SimulateLaserScan(scene, pose, laser, rng);
    mapper.Integrate(scan, pose);
    positions.push_back(pose.translation());
  }
  const auto mask = VisibleMask(room, positions, laser.range_max_m);
  const auto c = CompareMaps(mapper.map(), room, &mask);
  ASSERT_TRUE(c.ok()) << c.error();
  // 1 cm range noise on 5 cm cells: every return lands within a cell of its wall.
  EXPECT_GT(c->precision, 0.99);
  EXPECT_GT(c->recall, 0.95);
  EXPECT_GT(c->free_agreement, 0.9);
}

}  // namespace
}  // namespace sonarfleet::mapping
