#include "core/slam/slam_front_end.h"

#include <algorithm>
#include <cmath>

namespace sonarfleet::slam {
namespace {

ScanMatcherOptions Widened(ScanMatcherOptions o, const SlamFrontEndOptions& f) {
  o.search_linear_window_m = f.no_odometry_linear_window_m;
  o.search_angular_window_rad = f.no_odometry_angular_window_rad;
  o.prior_translation_weight = o.prior_rotation_weight = 0;  // constant velocity is no measurement
  o.prior_sigma_m = f.no_odometry_prior_sigma_m;
  o.prior_sigma_rad = f.no_odometry_prior_sigma_rad;
  return o;
}

}  // namespace

SlamFrontEnd::SlamFrontEnd(const SlamFrontEndOptions& options)
    : options_(options), matcher_(options.matcher), wide_matcher_(Widened(options.matcher, options)),
      map_(options.map) {}

std::vector<Eigen::Vector2d> SlamFrontEnd::ScanPoints(const sensors::LaserScan& scan, int* rejected) const {
  std::vector<Eigen::Vector2d> points;
  points.reserve(scan.ranges.size());
  const double lo = std::max(options_.min_range_m, scan.range_min_m);
  const double hi = scan.range_max_m > 0 ? std::min(options_.max_range_m, scan.range_max_m) : options_.max_range_m;
  int bad = 0;
  for (size_t i = 0; i < scan.ranges.size(); ++i) {
    const double r = scan.ranges[i];
    // A range at the scanner's maximum is a "no return" marker, not a surface.
    if (!std::isfinite(r) || r < lo || r > hi || (scan.range_max_m > 0 && r >= scan.range_max_m)) {
      ++bad;
      continue;
    }
    const double a = scan.angle_min_rad + static_cast<double>(i) * scan.angle_increment_rad;
    points.push_back(scan.mount * Eigen::Vector2d(r * std::cos(a), r * std::sin(a)));
  }
  if (rejected != nullptr) *rejected = bad;
  return points;
}

Result<SlamUpdate> SlamFrontEnd::AddScan(const sensors::LaserScan& scan,
                                         const std::optional<geometry::Pose2>& odometry) {
  if (odometry && !odometry->IsFinite()) return Result<SlamUpdate>::Failure("odometry pose is not finite");
  if (!std::isfinite(scan.angle_min_rad) || !std::isfinite(scan.angle_increment_rad) || !scan.mount.IsFinite())
    return Result<SlamUpdate>::Failure("laser scan beam geometry or mount is not finite");
  if (num_scans_ > 0 && odometry.has_value() != last_odometry_.has_value())
    return Result<SlamUpdate>::Failure("odometry given for some scans but not others");

  SlamUpdate up;
  const std::vector<Eigen::Vector2d> points = ScanPoints(scan, &up.beams_rejected);
  up.num_points = static_cast<int>(points.size());
  const Eigen::Vector2d ray_origin = scan.mount.translation();

  if (num_scans_ == 0) {
    pose_ = previous_pose_ = odometry.value_or(geometry::Pose2());
    up.pose = up.prior = pose_;
    up.first = true;
    up.degenerate = up.num_points < options_.matcher.min_points;
    last_map_pose_ = pose_;
    if (!points.empty()) up.map_updated = map_.Integrate(pose_, ray_origin, points);
  } else {
    // Prediction: odometry step, else constant velocity.
    const geometry::Pose2 prior =
        odometry ? pose_ * geometry::Between(*last_odometry_, *odometry) : pose_ * geometry::Between(previous_pose_, pose_);
    up.prior = prior;
    const ScanMatch m = (odometry ? matcher_ : wide_matcher_).Match(map_, points, prior);
    up.pose = m.pose;
    up.covariance = m.covariance;
    up.score = m.score;
    up.iterations = m.iterations;
    up.degenerate = m.degenerate;
    up.poor = m.poor;
    if (m.poor && odometry && options_.fall_back_to_odometry_when_poor) {
      up.pose = prior;
      up.used_fallback = true;
    }
    previous_pose_ = pose_;
    pose_ = up.pose;
    const geometry::Pose2 moved = geometry::Between(last_map_pose_, pose_);
    if (!points.empty() && (std::hypot(moved.x, moved.y) > options_.map_update_distance_m ||
                            std::abs(moved.theta) > options_.map_update_angle_rad)) {
      up.map_updated = map_.Integrate(pose_, ray_origin, points);  // false: beyond the map's maximum extent
      if (up.map_updated) last_map_pose_ = pose_;
    }
  }
  if (up.degenerate) ++num_degenerate_;
  if (up.poor) ++num_poor_;
  last_odometry_ = odometry;
  ++num_scans_;
  return up;
}

}  // namespace sonarfleet::slam
