#include "core/sensors/range_scene.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace sonarfleet::sensors {

RangeScene::RangeScene(grid::DistanceField walls, std::vector<Segment> segments)
    : walls_(std::move(walls)), segments_(std::move(segments)) {}

namespace {

// Ray parameter where the ray from o along unit d leaves the grid's rectangle (slab
// method in grid coordinates); 0 when o is outside it.
double ExitDistance(const grid::GridGeometry& g, const Eigen::Vector2d& o, const Eigen::Vector2d& d) {
  const Eigen::Vector2d og = g.WorldToGrid(o) * g.resolution_m;
  const Eigen::Vector2d dg = g.origin.rotation().transpose() * d;
  const double size[2] = {g.width_m(), g.height_m()};
  double t_exit = std::numeric_limits<double>::infinity();
  for (int k = 0; k < 2; ++k) {
    if (og[k] < 0.0 || og[k] > size[k]) return 0.0;
    if (dg[k] > 1e-12) t_exit = std::min(t_exit, (size[k] - og[k]) / dg[k]);
    if (dg[k] < -1e-12) t_exit = std::min(t_exit, -og[k] / dg[k]);
  }
  return t_exit;
}

}  // namespace

RayHit RangeScene::CastWalls(const Eigen::Vector2d& o, const Eigen::Vector2d& d, double max_range) const {
  const double res = walls_.geometry().resolution_m;
  // A cell centre at distance 0 is occupied; its surface lies half a cell away.
  const double surface = 0.5 * res;
  // Outside the grid counts as solid: a ray stops at the map's edge, never beyond it.
  const double t_exit = ExitDistance(walls_.geometry(), o, d);
  RayHit hit;
  double t = 0.0;
  while (t <= max_range) {
    if (t >= t_exit) {
      hit.hit = true;
      hit.range_m = t_exit;
      hit.normal = -d;
      return hit;
    }
    const Eigen::Vector2d p = o + t * d;
    const double dist = walls_.At(p);
    if (dist <= surface) {
      hit.hit = true;
      hit.range_m = t;
      Eigen::Vector2d n = walls_.Gradient(o + std::max(0.0, t - res) * d);
      hit.normal = n.squaredNorm() > 1e-12 ? Eigen::Vector2d(n.normalized()) : Eigen::Vector2d(-d);
      return hit;
    }
    // Sphere tracing: nothing is closer than `dist` minus the cell's half-diagonal.
    t = std::min(t + std::max(dist - 0.75 * res, 0.3 * res), std::max(t, t_exit));
  }
  return hit;
}

RayHit RangeScene::Cast(const Eigen::Vector2d& o, double angle, double max_range, SensorKind kind,
                        int ignore_disc_id) const {
  const Eigen::Vector2d d(std::cos(angle), std::sin(angle));
  RayHit best = CastWalls(o, d, max_range);
  auto consider = [&](double t, const Eigen::Vector2d& n) {
    if (t < 0.0 || t > max_range || (best.hit && t >= best.range_m)) return;
    best.hit = true;
    best.range_m = t;
    best.normal = n.dot(d) > 0 ? Eigen::Vector2d(-n) : n;
  };
  for (const Segment& s : segments_) {
    if (kind == SensorKind::kLaser && !s.laser_visible) continue;
    const Eigen::Vector2d e = s.b - s.a;
    const double denom = d.x() * e.y() - d.y() * e.x();
    if (std::abs(denom) < 1e-12) continue;
    const Eigen::Vector2d w = s.a - o;
    const double t = (w.x() * e.y() - w.y() * e.x()) / denom;
    const double u = (w.x() * d.y() - w.y() * d.x()) / denom;
    if (u < 0.0 || u > 1.0) continue;
    consider(t, Eigen::Vector2d(-e.y(), e.x()).normalized());
  }
  const double reach = best.hit ? best.range_m : max_range;
  for (const Disc& c : discs_) {
    if (c.id == ignore_disc_id) continue;
    const Eigen::Vector2d w = o - c.center;
    if (w.squaredNorm() > (reach + c.radius_m) * (reach + c.radius_m)) continue;
    const double b = w.dot(d);
    const double disc = b * b - (w.squaredNorm() - c.radius_m * c.radius_m);
    if (disc < 0.0) continue;
    const double t = -b - std::sqrt(disc);
    if (t < 0.0) continue;  // origin inside the disc: ignore
    consider(t, (o + t * d - c.center).normalized());
  }
  return best;
}

}  // namespace sonarfleet::sensors
