#include "core/calibration/room_finder.h"

#include <algorithm>
#include <cmath>

namespace sonarfleet::calibration {

std::optional<double> DominantWallAxis(const std::vector<Line2>& lines) {
  double s = 0.0, c = 0.0;
  for (const Line2& l : lines) {
    const double w = l.length() * l.num_inliers;
    const double a = std::atan2(l.normal.y(), l.normal.x());
    s += w * std::sin(4.0 * a);
    c += w * std::cos(4.0 * a);
  }
  if (s == 0.0 && c == 0.0) return std::nullopt;
  double axis = 0.25 * std::atan2(s, c);  // (-45, 45] deg
  if (axis <= -M_PI / 4) axis += M_PI / 2;
  return axis;
}

RoomProbe ProbeRoom(const slam::GridLevel& level, const Eigen::Vector2d& position, double axis_rad,
                    const RoomFinderOptions& o) {
  RoomProbe probe;
  for (int side = 0; side < 4; ++side) {
    const double a = axis_rad + side * M_PI / 2;
    const Eigen::Vector2d dir(std::cos(a), std::sin(a));
    const Eigen::Vector2d across(-dir.y(), dir.x());
    std::vector<double> walls, open;
    for (int r = 0; r < o.num_rays; ++r) {
      const double off = o.num_rays > 1 ? -o.ray_spread_m + 2.0 * o.ray_spread_m * r / (o.num_rays - 1) : 0.0;
      const Eigen::Vector2d p0 = position + off * across;
      bool hit = false;
      double t = 0.0;
      for (; t < o.max_distance_m; t += o.step_m) {
        const Eigen::Vector2d p = p0 + t * dir;
        if (!level.ObservedAt(p)) {
          if (t < o.self_radius_m) continue;
          break;
        }
        if (level.ProbabilityAt(p) >= o.occupied_probability) {
          hit = true;
          break;
        }
      }
      (hit ? walls : open).push_back(t);
    }
    RoomSide& s = probe.sides[side];
    if (static_cast<int>(walls.size()) >= o.min_wall_rays) {
      s.wall = true;
      s.distance_m = *std::min_element(walls.begin(), walls.end());
    } else {
      std::vector<double> all = walls;
      all.insert(all.end(), open.begin(), open.end());
      std::nth_element(all.begin(), all.begin() + all.size() / 2, all.end());
      s.distance_m = all[all.size() / 2];
    }
  }
  return probe;
}

RoomBox RoomInterior(const RoomProbe& probe, const Eigen::Vector2d& position, double axis_rad, double step_m) {
  const double c = std::cos(axis_rad), s = std::sin(axis_rad);
  const Eigen::Vector2d q(c * position.x() + s * position.y(), -s * position.x() + c * position.y());
  const double h = 0.5 * step_m;
  RoomBox box;
  box.max = q + Eigen::Vector2d(probe.sides[0].distance_m - h, probe.sides[1].distance_m - h);
  box.min = q - Eigen::Vector2d(probe.sides[2].distance_m - h, probe.sides[3].distance_m - h);
  return box;
}

}  // namespace sonarfleet::calibration
