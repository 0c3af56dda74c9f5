#include "core/control/path_follower.h"

#include <algorithm>
#include <cmath>

namespace sonarfleet::control {

namespace {

constexpr double kTinyM = 1e-9;

// Closest point of segment a-b to p, as the fraction t in [0, 1].
double ClosestFraction(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& p) {
  const Eigen::Vector2d d = b - a;
  const double len2 = d.squaredNorm();
  return len2 > kTinyM * kTinyM ? std::clamp((p - a).dot(d) / len2, 0.0, 1.0) : 0.0;
}

// The larger t with |f + t d| = r, for |f| < r (f: start relative to the circle centre).
double CircleExit(const Eigen::Vector2d& f, const Eigen::Vector2d& d, double r) {
  const double a = d.squaredNorm();
  const double b = 2.0 * f.dot(d);
  const double c = f.squaredNorm() - r * r;
  return (-b + std::sqrt(std::max(0.0, b * b - 4.0 * a * c))) / (2.0 * a);
}

}  // namespace

const char* ToString(FollowStatus status) {
  switch (status) {
    case FollowStatus::kNoPath:
      return "no-path";
    case FollowStatus::kFollowing:
      return "following";
    case FollowStatus::kRotatingToGoalHeading:
      return "rotating-to-goal-heading";
    case FollowStatus::kArrived:
      return "arrived";
    case FollowStatus::kOffPath:
      return "off-path";
  }
  return "?";
}

PathFollower::PathFollower(const PathFollowerOptions& options, const kinematics::MotionLimits& limits)
    : options_(options), limits_(limits) {}

bool PathFollower::SetPath(const std::vector<geometry::Pose2>& path_map) {
  Clear();
  if (path_map.empty()) return false;
  for (const auto& p : path_map)
    if (!p.IsFinite()) return false;
  path_ = path_map;
  cumulative_m_.assign(path_.size(), 0.0);
  for (size_t i = 1; i < path_.size(); ++i)
    cumulative_m_[i] = cumulative_m_[i - 1] + (path_[i].translation() - path_[i - 1].translation()).norm();
  return true;
}

void PathFollower::Clear() {
  path_.clear();
  cumulative_m_.clear();
  progress_m_ = 0.0;
  projected_ = false;
  xy_reached_ = false;
  arrived_ = false;
}

PathFollower::Projection PathFollower::Project(const Eigen::Vector2d& p, double from_m, double to_m) const {
  Projection best;
  best.distance_m = (p - path_.front().translation()).norm();
  for (size_t i = 0; i + 1 < path_.size(); ++i) {
    if (cumulative_m_[i + 1] < from_m) continue;
    if (cumulative_m_[i] > to_m) break;
    const Eigen::Vector2d a = path_[i].translation(), b = path_[i + 1].translation();
    const double t = ClosestFraction(a, b, p);
    const double d = (a + t * (b - a) - p).norm();
    if (d < best.distance_m) {
      best.distance_m = d;
      best.segment = i;
      best.along_m = cumulative_m_[i] + t * (cumulative_m_[i + 1] - cumulative_m_[i]);
    }
  }
  return best;
}

Eigen::Vector2d PathFollower::PointAt(double along_m) const {
  if (along_m <= 0.0 || path_.size() == 1) return path_.front().translation();
  for (size_t i = 0; i + 1 < path_.size(); ++i) {
    if (cumulative_m_[i + 1] < along_m) continue;
    const double len = cumulative_m_[i + 1] - cumulative_m_[i];
    const double t = len > kTinyM ? (along_m - cumulative_m_[i]) / len : 0.0;
    return path_[i].translation() + t * (path_[i + 1].translation() - path_[i].translation());
  }
  return path_.back().translation();
}

Eigen::Vector2d PathFollower::PointAlongPath(double distance_ahead_m) const {
  return PointAt(progress_m_ + distance_ahead_m);
}

Eigen::Vector2d PathFollower::Lookahead(const Eigen::Vector2d& robot, const Projection& proj,
                                        double lookahead_m) const {
  // The first path point at distance lookahead_m from the robot, past its projection.
  Eigen::Vector2d a = PointAt(proj.along_m);
  // Farther off the path than the lookahead: the point lookahead_m further along it, so
  // the robot rejoins the path at an angle rather than head-on.
  if ((a - robot).norm() >= lookahead_m) return PointAt(proj.along_m + lookahead_m);
  for (size_t i = proj.segment; i + 1 < path_.size(); ++i) {
    const Eigen::Vector2d b = path_[i + 1].translation();
    if ((b - robot).norm() >= lookahead_m) return a + CircleExit(a - robot, b - a, lookahead_m) * (b - a);
    a = b;
  }
  // The goal is within the lookahead: pursue a point on the last segment extended past
  // the goal (RPP's interpolation after the goal) so the curvature stays bounded, unless
  // the robot is already past the goal, then the goal itself.
  const Eigen::Vector2d goal = path_.back().translation();
  for (size_t i = path_.size() - 1; i > 0; --i) {
    const Eigen::Vector2d d = goal - path_[i - 1].translation();
    if (d.norm() < 1e-6) continue;
    const Eigen::Vector2d dir = d.normalized();
    if ((goal - robot).dot(dir) <= 0.0) return goal;
    return goal + CircleExit(goal - robot, dir, lookahead_m) * dir;
  }
  return goal;
}

FollowResult PathFollower::Compute(const geometry::Pose2& pose_map, const kinematics::Twist& current,
                                   double dt_s) {
  FollowResult res;
  if (path_.empty()) {
    res.twist = kinematics::LimitTwist(limits_, current, {}, dt_s);
    return res;
  }
  const Eigen::Vector2d robot = pose_map.translation();
  const double from_m = projected_ ? progress_m_ - options_.projection_backtrack_m : 0.0;
  const double to_m = projected_ ? progress_m_ + options_.projection_window_m : path_length_m();
  const Projection proj = Project(robot, from_m, to_m);
  progress_m_ = proj.along_m;
  projected_ = true;

  const geometry::Pose2& goal = path_.back();
  res.distance_remaining_m = path_length_m() - proj.along_m;
  res.cross_track_error_m = proj.distance_m;
  res.distance_to_goal_m = (goal.translation() - robot).norm();
  const double lookahead_m = std::clamp(std::abs(current.v_mps) * options_.lookahead_time_s,
                                        options_.min_lookahead_m, options_.max_lookahead_m);
  res.lookahead_map = Lookahead(robot, proj, lookahead_m);
  res.progress_point_map = PointAt(proj.along_m + options_.progress_point_distance_m);

  // Turning in place to an angle error: no faster than a stop at half the angular
  // deceleration limit allows (omega <= sqrt(2 (alpha / 2) |error|)), so it does not overshoot.
  auto rotate = [&](double error_rad) {
    const double w = std::min({options_.rotate_in_place_omega_radps, limits_.max_omega_radps,
                               std::sqrt(limits_.max_alpha_radps2 * std::abs(error_rad))});
    return kinematics::Twist{0.0, std::copysign(w, error_rad)};
  };

  kinematics::Twist target;
  // Arrival only near the end of the path, so a path passing by its own goal is followed.
  if (!xy_reached_ && res.distance_to_goal_m <= options_.xy_goal_tolerance_m &&
      res.distance_remaining_m <= options_.max_lookahead_m + options_.xy_goal_tolerance_m)
    xy_reached_ = true;
  if (xy_reached_) {
    // Stateful goal check (as nav2's): once the position is reached only the heading counts.
    const double yaw_error = geometry::NormalizeAngle(goal.theta - pose_map.theta);
    if (!arrived_ && options_.yaw_goal_tolerance_rad &&
        std::abs(yaw_error) > *options_.yaw_goal_tolerance_rad) {
      res.status = FollowStatus::kRotatingToGoalHeading;
      target = rotate(yaw_error);
    } else {
      arrived_ = true;
      res.status = FollowStatus::kArrived;
    }
  } else {
    res.status = res.cross_track_error_m > options_.max_cross_track_error_m ? FollowStatus::kOffPath
                                                                            : FollowStatus::kFollowing;
    const Eigen::Vector2d carrot = pose_map.Inverse() * res.lookahead_map;
    const double l2 = carrot.squaredNorm();
    const double bearing = std::atan2(carrot.y(), carrot.x());
    // Pure pursuit: the arc through the robot, tangent to its heading, and the carrot
    // (Coulter 1992): curvature 2 y / L^2.
    const double kappa = l2 > kTinyM ? 2.0 * carrot.y() / l2 : 0.0;
    res.curvature_1pm = kappa;
    if (std::abs(bearing) > options_.rotate_in_place_angle_rad) {
      target = rotate(bearing);
    } else {
      const double cruise = std::min(options_.desired_v_mps, limits_.max_v_mps);
      double v = cruise;
      const double radius_m = std::abs(kappa) > kTinyM ? 1.0 / std::abs(kappa) : HUGE_VAL;
      if (radius_m < options_.regulated_min_radius_m)
        v = std::min(
            v, std::max(cruise * radius_m / options_.regulated_min_radius_m, options_.min_regulated_v_mps));
      const double d = std::max(res.distance_remaining_m, res.distance_to_goal_m);
      if (d < options_.approach_distance_m)
        v = std::min(v, std::max(cruise * d / options_.approach_distance_m, options_.min_approach_v_mps));
      double w = v * kappa;
      if (std::abs(w) > limits_.max_omega_radps) {  // keep the curvature: slow down instead
        v = limits_.max_omega_radps / std::abs(kappa);
        w = std::copysign(limits_.max_omega_radps, kappa);
      }
      target = {v, w};
    }
  }
  res.twist = kinematics::LimitTwist(limits_, current, target, dt_s);
  return res;
}

}  // namespace sonarfleet::control
