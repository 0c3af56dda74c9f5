#include "core/localization/laser_likelihood_field.h"

#include <cassert>
#include <cmath>

#include "core/grid/distance_field.h"

namespace sonarfleet::localization {

namespace {

// Probabilistic Robotics table 6.3, line 8, in the log.
double LogP(double d, double z_max, const LaserLikelihoodFieldOptions& o) {
  const double s = o.sigma_hit_m;
  const double hit = std::exp(-0.5 * d * d / (s * s)) / (s * std::sqrt(2.0 * M_PI));
  return std::log(o.z_hit * hit + o.z_rand / z_max);
}

constexpr double kReferenceBeams = 8.0;  // the fit is per this many beams, as SonarMcl's per 8 readings

}  // namespace

LaserLikelihoodField::LaserLikelihoodField(const grid::OccupancyGrid& map, double z_max_m,
                                           const LaserLikelihoodFieldOptions& options)
    : options_(options) {
  const auto& g = map.geometry();
  assert(g.origin.theta == 0.0 && z_max_m > 0);  // axis-aligned maps (map_server convention)
  origin_x_ = static_cast<float>(g.origin.x);
  origin_y_ = static_cast<float>(g.origin.y);
  inv_resolution_ = static_cast<float>(1.0 / g.resolution_m);
  width_ = g.width;
  height_ = g.height;
  // d: from a free cell, the distance to the nearest solid one (occupied or unknown: what the
  // laser stops at, as in the simulator's scene); from a solid cell, the distance to the
  // nearest free one. Were solid cells all d = 0, the unknown regions of a SLAM map (outside
  // the building, unexplored rooms) would score every end point falling deep into them as a
  // perfect hit, and wrong poses would fit as well as the right one.
  grid::DistanceFieldOptions df;
  df.unknown_is_occupied = true;
  df.max_distance_m = options.max_distance_m;
  const grid::DistanceField to_solid(map, df);
  grid::OccupancyGrid inverse(g);
  for (int cy = 0; cy < height_; ++cy)
    for (int cx = 0; cx < width_; ++cx) inverse.SetProbability(cx, cy, map.IsFree(cx, cy) ? 0.99 : 0.01);
  const grid::DistanceField to_free(inverse, df);
  far_log_p_ = static_cast<float>(LogP(options.max_distance_m, z_max_m, options));
  log_p_.resize(static_cast<size_t>(width_) * height_);
  for (int cy = 0; cy < height_; ++cy)
    for (int cx = 0; cx < width_; ++cx) {
      const double d = map.IsFree(cx, cy) ? to_solid.AtCell(cx, cy) : to_free.AtCell(cx, cy);
      log_p_[static_cast<size_t>(cy) * width_ + cx] = static_cast<float>(LogP(d, z_max_m, options));
    }
}

std::vector<Eigen::Vector2f> LaserLikelihoodField::EndPoints(const sensors::LaserScan& scan) const {
  std::vector<int> returns;
  for (size_t i = 0; i < scan.ranges.size(); ++i) {
    const float r = scan.ranges[i];
    if (std::isfinite(r) && r >= scan.range_min_m && r <= scan.range_max_m) returns.push_back(static_cast<int>(i));
  }
  std::vector<Eigen::Vector2f> points;
  const size_t n = std::min(returns.size(), static_cast<size_t>(std::max(0, options_.max_beams)));
  points.reserve(n);
  for (size_t k = 0; k < n; ++k) {
    const int i = returns[k * returns.size() / n];
    const double a = scan.angle_min_rad + scan.angle_increment_rad * i;
    const Eigen::Vector2d p = scan.mount * Eigen::Vector2d(scan.ranges[i] * std::cos(a), scan.ranges[i] * std::sin(a));
    points.push_back(p.cast<float>());
  }
  return points;
}

float LaserLikelihoodField::LogLikelihood(float x, float y, float theta, const std::vector<Eigen::Vector2f>& end_points,
                                          double* fit) const {
  const float c = std::cos(theta), s = std::sin(theta);
  float sum = 0.f;
  for (const auto& e : end_points) sum += LogLikelihoodAt(x + c * e.x() - s * e.y(), y + s * e.x() + c * e.y());
  if (fit) *fit = end_points.empty() ? 1.0 : std::exp(sum / end_points.size() * kReferenceBeams);
  return static_cast<float>(options_.likelihood_exponent) * sum;
}

}  // namespace sonarfleet::localization
