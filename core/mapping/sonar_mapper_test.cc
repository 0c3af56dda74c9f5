// The Moravec & Elfes cone model and what it must not do: paint obstacles at max range,
// keep an obstacle that went away, erase a wall the beam only grazes, paint a late echo
// behind a known wall. Numbers come from the model's own weights.
#include "core/mapping/sonar_mapper.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "core/common/testing/test_grids.h"

namespace sonarfleet::mapping {
namespace {

constexpr double kRes = 0.05;

// 10 x 10 m, origin (0, 0).
grid::GridGeometry Geometry() { return testing_support::FreeGrid(200, 200, kRes).geometry(); }

robot::RobotModel OneSonar(const geometry::Pose2& mount = {}) {
  robot::RobotModel m;
  m.sonar.mounts = {{0, mount, 0}};
  return m;  // default cone: 15 deg half-angle, 0.02-4 m, critical angle 30 deg
}

// Centre of the cell (cx, cy) of Geometry().
Eigen::Vector2d Center(int cx, int cy) { return Geometry().CellCenter(cx, cy); }

float At(const SonarMapper& m, const Eigen::Vector2d& p) {
  const Eigen::Vector2i c = m.map().geometry().WorldToCell(p);
  return m.map().LogOdds(c.x(), c.y());
}

TEST(SonarMapperTest, OneEchoFollowsTheConeModel) {
  SonarMapperOptions o;
  SonarMapper mapper(Geometry(), OneSonar(), o);
  const Eigen::Vector2d s = Center(40, 100);  // on a cell centre: cells along x are on the axis
  mapper.IntegrateReading({s.x(), s.y(), 0.0}, 2.0, sensors::SonarStatus::kValid);
  // On the axis at the echo: the full occupied evidence.
  EXPECT_NEAR(At(mapper, s + Eigen::Vector2d(2.0, 0)), o.occupied_log_odds, 1e-5);
  // On the axis halfway: free, falling with range as 1 - (1 - w_echo) (d / r)^2.
  const double w_half = 1.0 - (1.0 - o.free_range_weight_at_echo) * 0.25;
  EXPECT_NEAR(At(mapper, s + Eigen::Vector2d(1.0, 0)), o.free_log_odds * w_half, 1e-5);
  // Off the axis by 10 deg at the echo: 1 - (10/15)^2 of it (the cell centre is within
  // half a cell of that point: angle within 0.7 deg, weight within 0.12).
  const Eigen::Vector2d off = s + 2.0 * Eigen::Vector2d(std::cos(10 * M_PI / 180), std::sin(10 * M_PI / 180));
  EXPECT_NEAR(At(mapper, off), o.occupied_log_odds * (1.0 - 4.0 / 9.0), 0.12 * o.occupied_log_odds);
  // Outside the cone (20 deg), beyond the arc, behind the sensor: nothing.
  EXPECT_EQ(At(mapper, s + 1.0 * Eigen::Vector2d(std::cos(20 * M_PI / 180), std::sin(20 * M_PI / 180))), 0.f);
  EXPECT_EQ(At(mapper, s + Eigen::Vector2d(2.2, 0)), 0.f);
  EXPECT_EQ(At(mapper, s + Eigen::Vector2d(-0.5, 0)), 0.f);
  EXPECT_EQ(mapper.stats().echoes, 1);
}

TEST(SonarMapperTest, NoEchoClearsUpToTheClearingRangeAndNeverPaints) {
  SonarMapperOptions o;
  o.no_echo_clearing_range_m = 2.0;
  SonarMapper mapper(Geometry(), OneSonar(), o);
  const Eigen::Vector2d s = Center(40, 100);
  for (int k = 0; k < 50; ++k) mapper.IntegrateReading({s.x(), s.y(), 0.0}, 4.0, sensors::SonarStatus::kNoEcho);
  const auto& l = mapper.map().log_odds();
  EXPECT_LE(*std::max_element(l.begin(), l.end()), 0.f);  // no phantom obstacle anywhere
  EXPECT_TRUE(mapper.map().IsFree(60, 100));               // 1 m: cleared
  EXPECT_EQ(At(mapper, s + Eigen::Vector2d(2.1, 0)), 0.f);  // beyond the clearing range
  EXPECT_EQ(At(mapper, s + Eigen::Vector2d(3.9, 0)), 0.f);  // not at max range either
  EXPECT_EQ(mapper.stats().no_echo, 50);
}

TEST(SonarMapperTest, EvidenceSaturates) {
  SonarMapperOptions o;
  SonarMapper mapper(Geometry(), OneSonar(), o);
  const Eigen::Vector2d s = Center(40, 100);
  for (int k = 0; k < 100; ++k) mapper.IntegrateReading({s.x(), s.y(), 0.0}, 1.5, sensors::SonarStatus::kValid);
  EXPECT_FLOAT_EQ(At(mapper, s + Eigen::Vector2d(1.5, 0)), o.log_odds_max);
  EXPECT_FLOAT_EQ(At(mapper, s + Eigen::Vector2d(0.5, 0)), o.log_odds_min);
}

TEST(SonarMapperTest, AnObstacleThatLeavesIsClearedInTheNumberOfReadingsTheModelSays) {
  SonarMapperOptions o;
  o.arc_half_thickness_m = 0.06;  // 1.2 cells: the arc is cells 69-71, none on its border
  SonarMapper mapper(Geometry(), OneSonar(), o);
  const Eigen::Vector2d s = Center(40, 100);
  const geometry::Pose2 pose(s.x(), s.y(), 0.0);
  for (int k = 0; k < 100; ++k) mapper.IntegrateReading(pose, 1.5, sensors::SonarStatus::kValid);
  // The echo arc is 3 cells deep (1.45-1.55 m); its near side is cell 69.
  const int near_x = 69, far_x = 71, y = 100;
  ASSERT_TRUE(mapper.map().IsOccupied(near_x, y));
  ASSERT_TRUE(mapper.map().IsOccupied(far_x, y));
  // The box is taken away: the sonar now hears the wall behind it at 3 m. Each reading
  // adds free * (1 - (1 - w_echo) (d / 3)^2) on the axis, from the clamp to "free".
  auto per_reading = [&](double d) { return -o.free_log_odds * (1.0 - (1.0 - o.free_range_weight_at_echo) * (d / 3.0) * (d / 3.0)); };
  const double to_free = o.log_odds_max - grid::ProbabilityToLogOdds(mapper.map().options().free_threshold);
  const int n = static_cast<int>(std::ceil(to_free / per_reading(1.45)));
  for (int k = 0; k < n - 1; ++k) mapper.IntegrateReading(pose, 3.0, sensors::SonarStatus::kValid);
  EXPECT_FALSE(mapper.map().IsFree(near_x, y)) << "free after " << n - 1 << " readings";
  for (int k = 0; k < 2; ++k) mapper.IntegrateReading(pose, 3.0, sensors::SonarStatus::kValid);
  EXPECT_TRUE(mapper.map().IsFree(near_x, y)) << "not free after " << n + 1 << " readings";
  // The cone stops at a known wall, so each deeper cell starts clearing once the one in
  // front of it is no longer a wall: all three are free within 3 n readings.
  EXPECT_FALSE(mapper.map().IsFree(far_x, y));
  for (int k = n + 1; k < 3 * n; ++k) mapper.IntegrateReading(pose, 3.0, sensors::SonarStatus::kValid);
  EXPECT_TRUE(mapper.map().IsFree(far_x, y));
  EXPECT_TRUE(mapper.map().IsOccupied(100, y));  // the wall at 3 m
}

// A wall along y = 6 m mapped by a sonar looking straight at it, then a sonar in front of
// it looking along it at 20 deg (incidence 55-85 deg, beyond the 30 deg critical angle):
// no echo, or a late multi-path echo at 2.8 m beyond the wall.
struct GrazingResult {
  int wall_cells_occupied = 0;
  int wall_cells = 0;
  int phantom_cells_behind = 0;
};

GrazingResult Grazing(const SonarMapperOptions& o) {
  SonarMapper mapper(Geometry(), OneSonar(), o);
  for (int pass = 0; pass < 3; ++pass)
    for (double x = 1.0; x <= 9.0; x += 0.05) mapper.IntegrateReading({x, 4.5, M_PI / 2}, 1.5, sensors::SonarStatus::kValid);
  for (int k = 0; k < 100; ++k) {
    mapper.IntegrateReading({2.0, 5.2, 20 * M_PI / 180}, 4.0, sensors::SonarStatus::kNoEcho);
    mapper.IntegrateReading({2.0, 5.2, 20 * M_PI / 180}, 2.8, sensors::SonarStatus::kValid);
  }
  GrazingResult r;
  const grid::GridGeometry g = Geometry();
  const int wall_row = g.WorldToCell({0.0, 6.0}).y();
  for (int cx = g.WorldToCell({3.2, 0}).x(); cx <= g.WorldToCell({5.0, 0}).x(); ++cx) {
    ++r.wall_cells;
    r.wall_cells_occupied += mapper.map().IsOccupied(cx, wall_row);
  }
  for (int cy = wall_row + 2; cy < g.height; ++cy)
    for (int cx = 0; cx < g.width; ++cx) r.phantom_cells_behind += mapper.map().IsOccupied(cx, cy);
  return r;
}

TEST(SonarMapperTest, GrazingReadingsDoNotEraseAWallNorPaintBehindIt) {
  const GrazingResult protected_wall = Grazing({});
  EXPECT_EQ(protected_wall.wall_cells_occupied, protected_wall.wall_cells);
  EXPECT_EQ(protected_wall.phantom_cells_behind, 0);
  // Without the specular handling the same readings erase the wall and paint the late
  // echo's arc behind it: the test can tell.
  SonarMapperOptions naive;
  naive.protect_grazing_walls = false;
  naive.skip_occluded_arcs = false;
  const GrazingResult erased = Grazing(naive);
  EXPECT_LT(erased.wall_cells_occupied, erased.wall_cells / 2);
  EXPECT_GT(erased.phantom_cells_behind, 10);
}

TEST(SonarMapperTest, ReadingsUseTheTrajectoryPoseAtTheirFiringTime) {
  // The robot drives from x = 2 to x = 4 in one second; the sonar sits 0.1 m ahead.
  TrajectoryOptions to;
  to.max_gap_s = 2.0;
  const Trajectory trajectory({{0, {2.025, 5.025, 0.0}}, {1000000, {4.025, 5.025, 0.0}}}, to);
  SonarMapper mapper(Geometry(), OneSonar({0.1, 0.0, 0.0}), {});
  sensors::SonarScan scan;
  scan.utime = 1000000;
  scan.readings = {{0, 1.0, sensors::SonarStatus::kValid, 500000},   // fired halfway: robot at x = 3.025
                   {0, 1.0, sensors::SonarStatus::kValid, 5000000},  // after the trajectory: no pose
                   {7, 1.0, sensors::SonarStatus::kValid, 500000}};  // no sonar 7 on this robot
  mapper.Integrate(scan, trajectory);
  EXPECT_NEAR(At(mapper, {4.125, 5.025}), SonarMapperOptions().occupied_log_odds, 1e-5);
  EXPECT_EQ(At(mapper, {5.125, 5.025}), 0.f);  // where the scan's own stamp would put it
  EXPECT_EQ(mapper.stats().readings, 3);
  EXPECT_EQ(mapper.stats().echoes, 1);
  EXPECT_EQ(mapper.stats().no_pose, 1);
  EXPECT_EQ(mapper.stats().unknown_sonar, 1);
}

TEST(SonarMapperTest, BadReadingsAreCountedAndChangeNothing) {
  SonarMapper mapper(Geometry(), OneSonar(), {});
  mapper.IntegrateReading({5, 5, 0}, std::nan(""), sensors::SonarStatus::kValid);
  mapper.IntegrateReading({5, 5, 0}, -1.0, sensors::SonarStatus::kValid);
  mapper.IntegrateReading({std::nan(""), 5, 0}, 1.0, sensors::SonarStatus::kValid);
  mapper.IntegrateReading({5, 5, 0}, 1.0, static_cast<sensors::SonarStatus>(42));
  mapper.IntegrateReading({5, 5, 0}, 0.01, sensors::SonarStatus::kValid);
  mapper.IntegrateReading({5, 5, 0}, 0.0, sensors::SonarStatus::kTooClose);
  mapper.IntegrateReading({50, 50, 0}, 1.0, sensors::SonarStatus::kValid);  // outside the grid: clipped
  EXPECT_EQ(mapper.stats().invalid, 4);
  EXPECT_EQ(mapper.stats().too_close, 2);
  const auto& l = mapper.map().log_odds();
  EXPECT_TRUE(std::all_of(l.begin(), l.end(), [](float v) { return v == 0.f; }));
}

TEST(SonarMapperTest, SecondPassUsesTheFirstPassWalls) {
  // Late echoes along the wall come FIRST here, before the wall is known: one pass paints
  // their arcs behind it (nothing ever clears there), the second pass knows the wall from
  // the start and does not.
  std::vector<sensors::SonarScan> scans;
  std::vector<geometry::StampedPose> poses;
  int64_t t = 0;
  auto add = [&](const geometry::Pose2& p, double range, sensors::SonarStatus status) {
    poses.push_back({t, p});
    sensors::SonarScan s;
    s.utime = t;
    s.readings = {{0, range, status, t}};
    scans.push_back(s);
    t += 100000;  // 0.1 s
  };
  for (int k = 0; k < 20; ++k) add({2.0, 5.2, 20 * M_PI / 180}, 2.8, sensors::SonarStatus::kValid);
  for (int sweep = 0; sweep < 3; ++sweep)
    for (double x = 1.0; x <= 9.0; x += 0.05) add({x, 4.5, M_PI / 2}, 1.49, sensors::SonarStatus::kValid);
  const Trajectory trajectory(poses);
  const grid::GridGeometry g = Geometry();
  const int row = g.WorldToCell({0, 5.99}).y();  // the echoes' row
  auto behind = [&](const SonarMapper& m) {
    int n = 0;
    for (int cy = row + 2; cy < g.height; ++cy)
      for (int cx = 0; cx < g.width; ++cx) n += m.map().IsOccupied(cx, cy);
    return n;
  };
  const auto one = BuildSonarMap(g, OneSonar(), {}, scans, trajectory, 1);
  const auto two = BuildSonarMap(g, OneSonar(), {}, scans, trajectory, 2);
  EXPECT_GT(behind(*one), 10);
  EXPECT_EQ(behind(*two), 0);
  EXPECT_TRUE(two->map().IsOccupied(g.WorldToCell({4.0, 6.0}).x(), row));
}

TEST(SonarMapperTest, ArcSupportPutsEachEchoWhereTheArcsCross) {
  // A post (one point) passed by a sonar looking sideways: every echo's arc is 2 r tan(15
  // deg) wide, so one pass smears an occupied band across the cone; with the first pass's
  // votes as support each echo goes to the part of its arc where the arcs cross: the post.
  const Eigen::Vector2d post(5.0, 6.0);
  const double beta = robot::RobotModel().sonar.model.half_angle_rad;
  std::vector<sensors::SonarScan> scans;
  std::vector<geometry::StampedPose> poses;
  int64_t t = 0;
  for (double x = 3.5; x <= 6.5; x += 0.02) {
    const geometry::Pose2 p{x, 4.5, M_PI / 2};
    const Eigen::Vector2d v = post - p.translation();
    const bool heard = std::abs(std::atan2(v.x(), v.y())) <= beta;
    poses.push_back({t, p});
    sensors::SonarScan s;
    s.utime = t;
    s.readings = {{0, heard ? v.norm() : 4.0, heard ? sensors::SonarStatus::kValid : sensors::SonarStatus::kNoEcho, t}};
    scans.push_back(s);
    t += 100000;
  }
  const Trajectory trajectory(poses);
  const grid::GridGeometry g = Geometry();
  // Occupied cells more than two cells from the post: the smear.
  auto smear = [&](const SonarMapper& m) {
    int n = 0;
    for (int cy = 0; cy < g.height; ++cy)
      for (int cx = 0; cx < g.width; ++cx)
        n += m.map().IsOccupied(cx, cy) && (g.CellCenter(cx, cy) - post).norm() > 2.5 * kRes;
    return n;
  };
  const auto one = BuildSonarMap(g, OneSonar(), {}, scans, trajectory, 1);
  SonarMapperOptions own_cell;  // each cell's own support, no window
  own_cell.arc_support_window_cells = 0;
  const auto two = BuildSonarMap(g, OneSonar(), own_cell, scans, trajectory, 2);
  const auto two_window = BuildSonarMap(g, OneSonar(), {}, scans, trajectory, 2);
  // The arc at 1.5 m is 2 * 1.5 * tan(15 deg) = 0.8 m (16 cells) wide: one pass paints a
  // band of the arcs; two passes keep the post, a few cells at the ends of the sweep
  // (where the post is at the cone's edge and few arcs cross) aside.
  EXPECT_GT(smear(*one), 15);
  EXPECT_LE(smear(*two), smear(*one) / 2);
  // The default window (+- 1 cell) keeps the cells next to a supported one: less of the
  // smear goes, but it still shrinks.
  EXPECT_LT(smear(*two_window), smear(*one));
  EXPECT_GE(smear(*two_window), smear(*two));
  const Eigen::Vector2i c = g.WorldToCell(post);
  for (const SonarMapper* m : {two.get(), two_window.get()}) {
    bool found = false;
    for (int dy = -1; dy <= 1; ++dy)
      for (int dx = -1; dx <= 1; ++dx) found = found || m->map().IsOccupied(c.x() + dx, c.y() + dy);
    EXPECT_TRUE(found);
    EXPECT_GT(m->stats().arc_cells_dropped, 0);
  }
  // One echo is worth one vote in total, spread over its arc.
  const auto& votes = one->arc_votes();
  double total = 0.0;
  for (float v : votes) total += v;
  EXPECT_NEAR(total, static_cast<double>(one->stats().echoes), 1e-3 * one->stats().echoes);
}

}  // namespace
}  // namespace sonarfleet::mapping
