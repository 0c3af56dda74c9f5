#include "core/calibration/wall_map.h"

#include <algorithm>
#include <cmath>

namespace sonarfleet::calibration {

namespace {

struct Wall {
  Eigen::Vector2d normal_sum = Eigen::Vector2d::Zero();
  double offset_sum = 0.0;
  double weight = 0.0;
  int scans = 0;
  int last_scan = -1;
  double s_min = 0.0, s_max = 0.0;  // extent along the direction of the first line
  Eigen::Vector2d normal() const { return normal_sum.normalized(); }
  double offset() const { return offset_sum / weight; }
};

}  // namespace

std::vector<Line2> FuseWalls(const std::vector<std::vector<Line2>>& lines_in_world, const WallMapOptions& o) {
  std::vector<Wall> walls;
  for (size_t k = 0; k < lines_in_world.size(); ++k) {
    for (const Line2& line : lines_in_world[k]) {
      Wall* match = nullptr;
      Eigen::Vector2d n = line.normal;
      double d = line.offset_m;
      for (Wall& w : walls) {
        const Eigen::Vector2d wn = w.normal();
        const double sign = n.dot(wn) >= 0.0 ? 1.0 : -1.0;
        if (sign * n.dot(wn) >= std::cos(o.merge_angle_rad) && std::abs(sign * d - w.offset()) <= o.merge_offset_m) {
          match = &w;
          n *= sign;
          d *= sign;
          break;
        }
      }
      if (match == nullptr) {
        walls.emplace_back();
        match = &walls.back();
        const Eigen::Vector2d dir(-n.y(), n.x());
        match->s_min = match->s_max = dir.dot(line.a);
      }
      const double w = line.num_inliers;
      match->normal_sum += w * n;
      match->offset_sum += w * d;
      match->weight += w;
      if (match->last_scan != int(k)) ++match->scans;
      match->last_scan = int(k);
      const Eigen::Vector2d nn = match->normal();
      const Eigen::Vector2d dir(-nn.y(), nn.x());
      for (const Eigen::Vector2d& p : {line.a, line.b}) {
        match->s_min = std::min(match->s_min, dir.dot(p));
        match->s_max = std::max(match->s_max, dir.dot(p));
      }
    }
  }
  std::vector<Line2> out;
  for (const Wall& w : walls) {
    if (w.scans < o.min_scans || w.s_max - w.s_min < o.min_length_m) continue;
    Line2 l;
    l.normal = w.normal();
    l.offset_m = w.offset();
    const Eigen::Vector2d dir(-l.normal.y(), l.normal.x());
    l.a = l.offset_m * l.normal + w.s_min * dir;
    l.b = l.offset_m * l.normal + w.s_max * dir;
    l.num_inliers = static_cast<int>(w.weight);
    out.push_back(l);
  }
  std::sort(out.begin(), out.end(), [](const Line2& x, const Line2& y) { return x.num_inliers > y.num_inliers; });
  return out;
}

}  // namespace sonarfleet::calibration
