#include "core/control/wander.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace sonarfleet::control {
namespace {
constexpr double kDeg = M_PI / 180.0;
}  // namespace

Wander::Wander(const WanderOptions& options, std::vector<robot::SonarMount> mounts, uint64_t seed)
    : options_(options), mounts_(std::move(mounts)), rng_(seed) {
  for (const auto& m : mounts_) ring_m_ = std::max(ring_m_, m.pose.translation().norm());
}

double Wander::CruiseSpeed(double front_m) const {
  const double slow = std::clamp((front_m - options_.stop_distance_m) /
                                     (options_.slow_distance_m - options_.stop_distance_m), 0.3, 1.0);
  return options_.cruise_v_mps * slow;
}

void Wander::OnSonar(const sensors::SonarScan& scan) {
  for (const auto& r : scan.readings)
    range_m_[r.index] = r.status == sensors::SonarStatus::kValid ? r.range_m
                        : r.status == sensors::SonarStatus::kTooClose ? scan.min_range_m
                                                                      : scan.max_range_m;
}

void Wander::OnOdometry(const sensors::OdometryMeasurement& odometry) { odom_ = odometry.pose; }

double Wander::Nearest(double lo, double hi) const {
  double best = std::numeric_limits<double>::infinity();
  for (const auto& m : mounts_) {
    const double a = geometry::NormalizeAngle(m.pose.theta);
    if (a < lo || a > hi) continue;
    auto it = range_m_.find(m.index);
    if (it != range_m_.end()) best = std::min(best, it->second);
  }
  return best;
}

void Wander::RestartClock() {
  progress_utime_ = -1;
  backup_until_utime_ = -1;
  next_wander_utime_ = 0;
  turn_direction_ = 0;
  has_heading_ = false;
  last_command_utime_ = -1;
  last_ = {};
}

kinematics::Twist Wander::FollowWall() {
  const int s = wall_side_;
  const double front = Nearest(-20 * kDeg, 20 * kDeg);
  // The wall's distance from the centre: the side sonar's echo, or the diagonal one's as if
  // the wall were parallel; the nearer of the two.
  const double side = s > 0 ? Nearest(70 * kDeg, 110 * kDeg) : Nearest(-110 * kDeg, -70 * kDeg);
  const double diag = s > 0 ? Nearest(25 * kDeg, 65 * kDeg) : Nearest(-65 * kDeg, -25 * kDeg);
  const double wall_m = std::min(side + ring_m_, (diag + ring_m_) * std::sqrt(0.5));
  kinematics::Twist cmd;
  if (front < options_.stop_distance_m) {
    cmd = {0.0, -s * options_.turn_omega_radps};
  } else {
    cmd.v_mps = CruiseSpeed(front);
    cmd.omega_radps = std::clamp(-s * options_.wall_gain_radps_per_m * (options_.wall_distance_m - wall_m),
                                 -0.5 * options_.turn_omega_radps, 0.5 * options_.turn_omega_radps);
  }
  heading_ = odom_.theta;
  return cmd;
}

kinematics::Twist Wander::Command(int64_t utime, bool map_guarded) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  kinematics::Twist cmd;
  if (last_command_utime_ >= 0) clock_s_ += std::clamp((utime - last_command_utime_) * 1e-6, 0.0, 0.5);
  last_command_utime_ = utime;

  // Stuck: the robot is told to move but its wheels report (almost) no progress.
  const bool idle = std::abs(last_.v_mps) < 0.02 && std::abs(last_.omega_radps) < 0.05;
  const bool progressed = (odom_.translation() - progress_pose_.translation()).norm() > 0.05 ||
                          std::abs(geometry::NormalizeAngle(odom_.theta - progress_pose_.theta)) > 0.3;
  if (progress_utime_ < 0 || idle || progressed) {
    progress_utime_ = utime;
    progress_pose_ = odom_;
  }
  if (backup_until_utime_ < utime && (utime - progress_utime_) * 1e-6 > options_.stuck_time_s) {
    backup_until_utime_ = utime + static_cast<int64_t>(options_.backup_time_s * 1e6);
    turn_direction_ = u(rng_) > 0 ? 1 : -1;
    progress_utime_ = -1;
  }
  const bool hold = options_.heading_hold_gain > 0.0;
  if (hold && !has_heading_) {
    heading_ = odom_.theta;
    has_heading_ = true;
  }
  if (utime < backup_until_utime_) {
    cmd = {-0.5 * options_.cruise_v_mps, turn_direction_ * options_.turn_omega_radps};
    heading_ = odom_.theta;
    last_ = cmd;
    return cmd;
  }

  if (options_.wall_follow_after_s > 0.0) {
    const double in_mode_s = clock_s_ - mode_start_s_;
    if (!following_wall_ && in_mode_s >= options_.wall_follow_after_s) {
      following_wall_ = true;
      mode_start_s_ = clock_s_;
      wall_side_ = u(rng_) > 0 ? 1 : -1;
    } else if (following_wall_ && in_mode_s >= options_.wall_follow_s) {
      following_wall_ = false;
      mode_start_s_ = clock_s_;
    }
    if (following_wall_) {
      cmd = FollowWall();
      last_ = cmd;
      return cmd;
    }
  }
  if (utime >= next_wander_utime_) {
    wander_omega_ = options_.wander_omega_radps * u(rng_);
    heading_ = geometry::NormalizeAngle(heading_ + options_.heading_jitter_rad * u(rng_));
    next_wander_utime_ = utime + static_cast<int64_t>(options_.wander_change_s * 1e6);
  }
  if (hold)
    wander_omega_ = std::clamp(options_.heading_hold_gain * geometry::NormalizeAngle(heading_ - odom_.theta),
                               -0.5 * options_.turn_omega_radps, 0.5 * options_.turn_omega_radps);
  const double front = Nearest(-50 * kDeg, 50 * kDeg);
  const double ahead_rad = (map_guarded ? std::min(options_.front_half_angle_deg, 50.0) : 50.0) * kDeg;
  const double ahead = Nearest(-ahead_rad, ahead_rad);
  const double diagonal_stop_m = map_guarded ? options_.diagonal_stop_distance_m : options_.stop_distance_m;
  const double left = Nearest(20 * kDeg, 160 * kDeg);
  const double right = Nearest(-160 * kDeg, -20 * kDeg);
  if (ahead < options_.stop_distance_m || front < diagonal_stop_m) {
    if (turn_direction_ == 0) turn_direction_ = left >= right ? 1 : -1;
    cmd = {0.0, turn_direction_ * options_.turn_omega_radps};
    heading_ = odom_.theta;  // leaves in the direction it turned to
  } else {
    turn_direction_ = 0;
    cmd.v_mps = CruiseSpeed(front);
    cmd.omega_radps = wander_omega_;
    if (left < options_.side_distance_m) cmd.omega_radps -= 0.6 * options_.turn_omega_radps;
    if (right < options_.side_distance_m) cmd.omega_radps += 0.6 * options_.turn_omega_radps;
  }
  last_ = cmd;
  return cmd;
}

}  // namespace sonarfleet::control
