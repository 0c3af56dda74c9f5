#pragma once
// What range sensors see: the occupancy map (walls), thin segments that only some
// sensors perceive (glass: invisible to the laser; table tops: above the laser plane),
// and discs (other robots). Rays are cast by sphere tracing on the map's distance field
// plus analytic intersections with segments and discs.
#include <Eigen/Core>
#include <vector>

#include "core/grid/distance_field.h"

namespace sonarfleet::sensors {

enum class SensorKind { kLaser, kSonar };

struct Segment {
  Eigen::Vector2d a = Eigen::Vector2d::Zero();  // map frame, m
  Eigen::Vector2d b = Eigen::Vector2d::Zero();
  bool laser_visible = false;  // glass and table tops: false
};

struct Disc {
  Eigen::Vector2d center = Eigen::Vector2d::Zero();  // map frame, m
  double radius_m = 0.0;
  int id = -1;
};

struct RayHit {
  bool hit = false;
  double range_m = 0.0;
  Eigen::Vector2d normal = Eigen::Vector2d::Zero();  // unit surface normal facing the ray
};

class RangeScene {
 public:
  RangeScene(grid::DistanceField walls, std::vector<Segment> segments);

  // Other robots; replaced every simulation step.
  void SetDiscs(std::vector<Disc> discs) { discs_ = std::move(discs); }
  const std::vector<Disc>& discs() const { return discs_; }
  const grid::DistanceField& walls() const { return walls_; }
  const std::vector<Segment>& segments() const { return segments_; }

  // Nearest surface along the ray within max_range_m that `kind` perceives. The disc
  // with id `ignore_disc_id` (the sensing robot itself) is skipped.
  RayHit Cast(const Eigen::Vector2d& origin, double angle_rad, double max_range_m, SensorKind kind,
              int ignore_disc_id = -1) const;

 private:
  RayHit CastWalls(const Eigen::Vector2d& origin, const Eigen::Vector2d& dir, double max_range_m) const;

  grid::DistanceField walls_;
  std::vector<Segment> segments_;
  std::vector<Disc> discs_;
};

}  // namespace sonarfleet::sensors
