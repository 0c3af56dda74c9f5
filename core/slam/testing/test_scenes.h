#pragma once
// Synthetic laser worlds for the SLAM tests: walls as laser-visible segments on a free grid,
// scans from the project's laser model (seeded noise).
#include <Eigen/Core>
#include <random>
#include <vector>

#include "core/common/testing/test_grids.h"
#include "core/geometry/pose2.h"
#include "core/grid/distance_field.h"
#include "core/sensors/laser_model.h"
#include "core/sensors/measurements.h"
#include "core/sensors/range_scene.h"

namespace sonarfleet::slam::testing {

inline sensors::Segment Wall(double ax, double ay, double bx, double by) {
  sensors::Segment s;
  s.a = {ax, ay};
  s.b = {bx, by};
  s.laser_visible = true;
  return s;
}

// A free 60 x 60 m grid (origin at -30, -30) and the given walls.
inline sensors::RangeScene SceneWithWalls(const std::vector<sensors::Segment>& walls) {
  grid::OccupancyGrid free = testing_support::FreeGrid(600, 600, 0.1);
  grid::GridGeometry g = free.geometry();
  g.origin = geometry::Pose2(-30, -30, 0);
  grid::OccupancyGrid moved(g);
  for (int y = 0; y < g.height; ++y)
    for (int x = 0; x < g.width; ++x) moved.SetLogOdds(x, y, free.LogOdds(x, y));
  return sensors::RangeScene(grid::DistanceField(moved), walls);
}

// A 10 x 8 m room (corners at (-5,-4) and (5,4)) with two pillars and a notch: every pose
// is constrained.
inline std::vector<sensors::Segment> FeatureRoomWalls() {
  std::vector<sensors::Segment> w = {Wall(-5, -4, 5, -4), Wall(5, -4, 5, 4),   Wall(5, 4, -5, 4),
                                     Wall(-5, 4, -5, -4), Wall(1, 1, 1.6, 1),  Wall(1.6, 1, 1.6, 1.5),
                                     Wall(1.6, 1.5, 1, 1.5), Wall(1, 1.5, 1, 1), Wall(-2, -2, -1.2, -2.6),
                                     Wall(-3, 4, -3, 3),   Wall(-3, 3, -2, 3), Wall(-2, 3, -2, 4)};
  return w;
}

// A 2 m wide corridor along x, 60 m long: a 4 m laser sees two parallel walls only.
inline std::vector<sensors::Segment> CorridorWalls() {
  return {Wall(-29, -1, 29, -1), Wall(-29, 1, 29, 1)};
}

// A 360-degree, 1-degree laser (0.05-`range` m, 1 cm noise), mounted at `mount`.
inline sensors::LaserModelOptions TestLaser(double range_m = 12.0) {
  sensors::LaserModelOptions o;
  o.angle_min_rad = -M_PI;
  o.angle_increment_rad = M_PI / 180.0;
  o.num_beams = 360;
  o.range_min_m = 0.05;
  o.range_max_m = range_m;
  o.range_noise_std_m = 0.01;
  return o;
}

inline sensors::LaserScan ScanAt(const sensors::RangeScene& scene, const geometry::Pose2& robot,
                                 const sensors::LaserModelOptions& laser, std::mt19937_64& rng,
                                 const geometry::Pose2& mount = {}) {
  sensors::LaserScan s;
  s.angle_min_rad = laser.angle_min_rad;
  s.angle_increment_rad = laser.angle_increment_rad;
  s.range_min_m = laser.range_min_m;
  s.range_max_m = laser.range_max_m;
  s.mount = mount;
  s.ranges = sensors::SimulateLaserScan(scene, robot * mount, laser, rng);
  return s;
}

// Endpoints of a scan in the robot frame (valid beams only).
inline std::vector<Eigen::Vector2d> Endpoints(const sensors::LaserScan& s) {
  std::vector<Eigen::Vector2d> pts;
  for (size_t i = 0; i < s.ranges.size(); ++i) {
    const double r = s.ranges[i];
    if (!(r >= s.range_min_m && r < s.range_max_m)) continue;
    const double a = s.angle_min_rad + i * s.angle_increment_rad;
    pts.push_back(s.mount * Eigen::Vector2d(r * std::cos(a), r * std::sin(a)));
  }
  return pts;
}

}  // namespace sonarfleet::slam::testing
