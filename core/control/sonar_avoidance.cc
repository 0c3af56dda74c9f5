#include "core/control/sonar_avoidance.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cassert>
#include <limits>

namespace sonarfleet::control {

namespace {

constexpr double kTiny = 1e-9;

// Footprint centre after the signed arc length s along curvature kappa from the origin
// heading +x (exact for constant curvature).
Eigen::Vector2d ArcPoint(double kappa, double s) {
  if (std::abs(kappa * s) < 1e-9) return {s, 0.5 * kappa * s * s};
  return {std::sin(kappa * s) / kappa, (1.0 - std::cos(kappa * s)) / kappa};
}

int64_t SecondsToUs(double s) { return static_cast<int64_t>(std::llround(s * 1e6)); }

}  // namespace

const char* ToString(AvoidanceState state) {
  switch (state) {
    case AvoidanceState::kClear:
      return "clear";
    case AvoidanceState::kSlowing:
      return "slowing";
    case AvoidanceState::kStopped:
      return "stopped";
    case AvoidanceState::kGoingAround:
      return "going-around";
  }
  return "?";
}

SonarAvoidance::SonarAvoidance(const SonarAvoidanceOptions& options, const robot::RobotModel& model)
    : options_(options),
      radius_m_(model.radius_m),
      limits_(model.limits),
      min_range_m_(model.sonar.model.min_range_m),
      half_angle_rad_(model.sonar.model.half_angle_rad) {
  assert(options_.sample_step_m > 0.0 && options_.readings_per_sonar >= 1 && options_.points_per_cone >= 1);
  for (const robot::SonarMount& m : model.sonar.mounts) mounts_[m.index] = m.pose;
}

void SonarAvoidance::Reset() {
  readings_.clear();
  ClearTrail();
  trail_fired_utime_.clear();
  EndGoAround();
}

void SonarAvoidance::ClearTrail() {
  trail_.clear();
  trail_moving_us_ = 0;
  trail_pose_.reset();
}

double SonarAvoidance::RangeOf(const Reading& r) const {
  return r.status == sensors::SonarStatus::kTooClose ? min_range_m_ : r.range_m;
}

std::vector<Eigen::Vector2d> SonarAvoidance::ConePoints(const geometry::Pose2& mount, double range_m) const {
  const int n = options_.points_per_cone;
  std::vector<Eigen::Vector2d> points;
  points.reserve(n);
  for (int k = 0; k < n; ++k) {
    const double a = n == 1 ? 0.0 : half_angle_rad_ * (2.0 * k / (n - 1) - 1.0);
    points.push_back(mount * Eigen::Vector2d(range_m * std::cos(a), range_m * std::sin(a)));
  }
  return points;
}

void SonarAvoidance::UpdateTrail(int64_t utime, const geometry::Pose2& pose) {
  if (options_.echo_trail_s <= 0.0) return;
  const geometry::Pose2 to_base = pose.Inverse();
  // Clearing: the newest echo of each sonar, against the points inside its cone.
  std::vector<std::pair<geometry::Pose2, double>> clear_rays;  // base to mount, range
  for (const auto& [index, history] : readings_) {
    if (history.empty()) continue;
    const Reading& newest = history.back();
    if (newest.status == sensors::SonarStatus::kValid && utime - newest.fired_utime <= SecondsToUs(options_.reading_timeout_s))
      clear_rays.emplace_back(mounts_.at(index).Inverse(), newest.range_m);
  }
  // The trail ages only while the robot moves.
  constexpr double kStillM = 1e-3, kStillRad = 1e-3;
  if (trail_pose_ && utime > trail_utime_ &&
      ((pose.translation() - trail_pose_->translation()).norm() > kStillM ||
       std::abs(geometry::NormalizeAngle(pose.theta - trail_pose_->theta)) > kStillRad))
    trail_moving_us_ += utime - trail_utime_;
  trail_pose_ = pose;
  trail_utime_ = utime;
  const int64_t expiry_us = SecondsToUs(options_.echo_trail_s);
  auto dropped = [&](const TrailPoint& t) {
    if (trail_moving_us_ - t.moving_us > expiry_us) return true;
    const Eigen::Vector2d b = to_base * t.fixed;
    if (b.norm() > options_.echo_trail_radius_m) return true;
    for (const auto& [to_mount, range_m] : clear_rays) {
      const Eigen::Vector2d m = to_mount * b;
      if (m.x() > 0.0 && std::abs(std::atan2(m.y(), m.x())) <= half_angle_rad_ + 1e-6 &&
          range_m > m.norm() + options_.echo_trail_clear_m)
        return true;
    }
    return false;
  };
  trail_.erase(std::remove_if(trail_.begin(), trail_.end(), dropped), trail_.end());
  for (const auto& [index, history] : readings_) {
    int64_t& newest = trail_fired_utime_.try_emplace(index, std::numeric_limits<int64_t>::min()).first->second;
    for (const Reading& r : history) {
      if (r.fired_utime <= newest) continue;
      newest = r.fired_utime;
      if (r.status == sensors::SonarStatus::kNoEcho || utime - r.fired_utime > expiry_us) continue;
      if (RangeOf(r) > options_.echo_trail_radius_m) continue;
      for (const Eigen::Vector2d& p : ConePoints(mounts_.at(index), RangeOf(r)))
        trail_.push_back({pose * p, trail_moving_us_});
    }
  }
}

std::vector<Eigen::Vector2d> SonarAvoidance::TrailPoints(const geometry::Pose2& pose) const {
  std::vector<Eigen::Vector2d> points;
  points.reserve(trail_.size());
  const geometry::Pose2 to_base = pose.Inverse();
  for (const TrailPoint& t : trail_) points.push_back(to_base * t.fixed);
  return points;
}

void SonarAvoidance::OnSonar(const sensors::SonarScan& scan) {
  for (const sensors::SonarMeasurement& m : scan.readings) {
    if (!mounts_.count(m.index)) {
      ++num_rejected_;
      continue;
    }
    // Oldest first, also when scans arrive out of order; only the newest few are kept.
    std::vector<Reading>& history = readings_[m.index];
    const Reading reading{m.range_m, m.status, m.fired_utime};
    history.insert(
        std::upper_bound(history.begin(), history.end(), reading,
                         [](const Reading& x, const Reading& y) { return x.fired_utime < y.fired_utime; }),
        reading);
    if (static_cast<int>(history.size()) > options_.readings_per_sonar) history.erase(history.begin());
  }
}

std::vector<Eigen::Vector2d> SonarAvoidance::ObstaclePoints(int64_t utime) const {
  return Points(utime, false);
}

std::vector<Eigen::Vector2d> SonarAvoidance::Points(int64_t utime, bool confirmed) const {
  std::vector<Eigen::Vector2d> points;
  const int64_t timeout_us = SecondsToUs(options_.reading_timeout_s);
  for (const auto& [index, history] : readings_) {
    const geometry::Pose2& mount = mounts_.at(index);
    std::vector<const Reading*> fresh;
    for (const Reading& r : history)
      if (utime - r.fired_utime <= timeout_us) fresh.push_back(&r);  // older ones are stale
    if (confirmed) {
      bool agree = fresh.size() >= 2;
      for (const Reading* r : fresh)
        agree = agree && r->status != sensors::SonarStatus::kNoEcho &&
                std::abs(RangeOf(*r) - RangeOf(*fresh.back())) <= options_.go_around_confirm_m;
      if (!agree) continue;
      fresh = {fresh.back()};
    }
    for (const Reading* r : fresh) {
      if (r->status == sensors::SonarStatus::kNoEcho) continue;  // free up to max range
      for (const Eigen::Vector2d& p : ConePoints(mount, RangeOf(*r))) points.push_back(p);
    }
  }
  return points;
}

std::vector<Eigen::Vector2d> SonarAvoidance::ObstaclePointsInMap(const geometry::Pose2& pose_map,
                                                                 int64_t utime) const {
  std::vector<Eigen::Vector2d> points = ObstaclePoints(utime);
  for (Eigen::Vector2d& p : points) p = pose_map * p;
  return points;
}

void SonarAvoidance::SweepArc(const std::vector<Eigen::Vector2d>& points, double kappa, int sign,
                              double length_m, double travel_m, double* free_m, double* clearance_m) const {
  const double inflated_m = radius_m_ + options_.safety_margin_m;
  std::vector<double> previous(points.size());
  double clearance = HUGE_VAL;
  for (size_t j = 0; j < points.size(); ++j) {
    previous[j] = points[j].norm();
    clearance = std::min(clearance, previous[j] - radius_m_);
  }
  double free = HUGE_VAL;
  const double step = options_.sample_step_m;
  const int n = static_cast<int>(std::ceil(std::max(length_m, travel_m) / step));
  for (int k = 1; k <= n && (free == HUGE_VAL || (k - 1) * step < travel_m); ++k) {
    const double s = k * step;
    const Eigen::Vector2d c = ArcPoint(kappa, sign * s);
    for (size_t j = 0; j < points.size(); ++j) {
      const double d = (points[j] - c).norm();
      if (s <= travel_m + 0.5 * step) clearance = std::min(clearance, d - radius_m_);
      // Contact counts only while approaching, so a point the robot is already
      // beside or leaving does not freeze it.
      if (free == HUGE_VAL && s <= length_m + 0.5 * step && d < inflated_m && d < previous[j])
        free = (k - 1) * step;
      previous[j] = d;
    }
  }
  *free_m = free;
  *clearance_m = clearance;
}

double SonarAvoidance::FreeDistance(const std::vector<Eigen::Vector2d>& points_base,
                                    const kinematics::Twist& twist, double length_m) const {
  if (std::abs(twist.v_mps) < kTiny) return HUGE_VAL;  // a rotating circle sweeps nothing new
  double free = HUGE_VAL, clearance = HUGE_VAL;
  SweepArc(points_base, twist.omega_radps / twist.v_mps, twist.v_mps > 0 ? 1 : -1, length_m, 0.0, &free,
           &clearance);
  return free;
}

double SonarAvoidance::AllowedSpeed(double free_distance_m) const {
  if (free_distance_m == HUGE_VAL) return limits_.max_v_mps;
  const double slack_m = free_distance_m - options_.stop_distance_m;
  if (slack_m <= 0.0) return 0.0;
  // Travel v tau during the latency, then v^2 / (2 a) braking: v tau + v^2 / (2 a) = slack.
  const double a = options_.braking_fraction * limits_.max_accel_mps2;
  const double at = a * options_.latency_s;
  return std::min(limits_.max_v_mps, -at + std::sqrt(at * at + 2.0 * a * slack_m));
}

bool SonarAvoidance::BestGoAround(const std::vector<Eigen::Vector2d>& points,
                                  const Eigen::Vector2d& goal_base, kinematics::Twist* best) const {
  const double horizon_s = options_.horizon_s;
  const double check_m = limits_.max_v_mps * horizon_s;  // also the longest travel in the horizon
  const int nv = std::max(1, options_.go_around_num_v);
  const int nw = std::max(2, options_.go_around_num_omega);
  const double v_top = std::min(options_.go_around_max_v_mps, limits_.max_v_mps);
  double current_clearance_m = HUGE_VAL;
  for (const Eigen::Vector2d& p : points)
    current_clearance_m = std::min(current_clearance_m, p.norm() - radius_m_);
  const double keep_m = std::min(current_clearance_m, options_.go_around_min_clearance_m);
  auto heading_score = [&](const Eigen::Vector2d& from, double heading_rad) {
    const Eigen::Vector2d to_goal = goal_base - from;
    return 0.5 *
           (1.0 + std::cos(geometry::NormalizeAngle(std::atan2(to_goal.y(), to_goal.x()) - heading_rad)));
  };
  auto clearance_score = [&](double clearance_m) {
    return std::min(clearance_m, options_.clearance_cap_m) / options_.clearance_cap_m;
  };

  double best_score = -HUGE_VAL;
  for (int iv = 1; iv <= nv; ++iv) {
    const double v = v_top * iv / nv;
    for (int iw = 0; iw < nw; ++iw) {
      const double w = limits_.max_omega_radps * (2.0 * iw / (nw - 1) - 1.0);
      const double kappa = w / v;
      const double travel_m =
          std::min(v * horizon_s, options_.go_around_max_turn_rad / std::max(std::abs(kappa), kTiny));
      double free_m = HUGE_VAL, clearance_m = HUGE_VAL;
      SweepArc(points, kappa, 1, check_m, travel_m, &free_m, &clearance_m);
      if (v > AllowedSpeed(free_m)) continue;     // DWA admissibility: it can stop on this arc
      if (clearance_m < keep_m - 1e-9) continue;  // and it does not squeeze past
      const Eigen::Vector2d end = ArcPoint(kappa, travel_m);
      const double progress_m = goal_base.norm() - (goal_base - end).norm();
      const double score = options_.weight_progress * progress_m / check_m +
                           options_.weight_heading * heading_score(end, kappa * travel_m) +
                           options_.weight_clearance * clearance_score(clearance_m) +
                           options_.weight_speed * v / limits_.max_v_mps;
      if (score > best_score) {
        best_score = score;
        *best = {v, w};
      }
    }
  }
  // Turning on the spot keeps the clearance (circular footprint); it is judged by the
  // heading it leads to and by how open the way straight ahead is there.
  if (rotated_in_place_rad_ < options_.go_around_max_rotation_rad) {
    const double w = std::min(options_.go_around_rotate_omega_radps, limits_.max_omega_radps);
    const double turn_rad = std::min(options_.go_around_max_turn_rad, w * horizon_s);
    for (const int sign : {-1, 1}) {
      if (turn_sign_ != 0 && sign != turn_sign_) continue;
      // Openness: the mean clear length straight ahead after half and all of the turn.
      double open = 0.0;
      for (const double fraction : {0.5, 1.0}) {
        const geometry::Pose2 inverse = geometry::Pose2(0.0, 0.0, sign * fraction * turn_rad).Inverse();
        std::vector<Eigen::Vector2d> turned;
        turned.reserve(points.size());
        for (const Eigen::Vector2d& p : points) turned.push_back(inverse * p);
        const double check = options_.go_around_open_check_m;
        open += 0.5 * std::min(FreeDistance(turned, {1.0, 0.0}, check), check) / check;
      }
      const double score = options_.weight_heading * heading_score(Eigen::Vector2d::Zero(), sign * turn_rad) +
                           options_.weight_clearance * open;
      if (score > best_score) {
        best_score = score;
        *best = {0.0, sign * w};
      }
    }
  }
  return best_score > -HUGE_VAL;
}

void SonarAvoidance::EndGoAround() {
  going_around_ = false;
  turn_sign_ = 0;
  rotated_in_place_rad_ = 0.0;
  obstructed_since_utime_ = -1;
  memory_.clear();
}

std::vector<Eigen::Vector2d> SonarAvoidance::WithMemory(const std::vector<Eigen::Vector2d>& points,
                                                        const AvoidanceRequest& request) const {
  std::vector<Eigen::Vector2d> all = points;
  all.insert(all.end(), request.map_points_base.begin(), request.map_points_base.end());
  if (!request.pose) return all;
  const geometry::Pose2 to_base = request.pose->Inverse();
  for (const Eigen::Vector2d& q : memory_) all.push_back(to_base * q);
  return all;
}

bool SonarAvoidance::ChordClear(const std::vector<Eigen::Vector2d>& points, const Eigen::Vector2d& target,
                                double length_m) const {
  const double len = std::min(target.norm(), length_m);
  if (len < options_.sample_step_m) return true;
  // In a frame whose x axis points at the target.
  const geometry::Pose2 inverse = geometry::Pose2(0.0, 0.0, std::atan2(target.y(), target.x())).Inverse();
  std::vector<Eigen::Vector2d> rotated;
  rotated.reserve(points.size());
  for (const Eigen::Vector2d& p : points) rotated.push_back(inverse * p);
  return FreeDistance(rotated, {1.0, 0.0}, len) == HUGE_VAL;
}

bool SonarAvoidance::ResumeOk(const std::vector<Eigen::Vector2d>& points,
                              const AvoidanceRequest& request) const {
  const kinematics::Twist& desired = request.desired;
  if (std::abs(desired.v_mps) > kTiny && FreeDistance(points, desired, options_.resume_clear_m) != HUGE_VAL)
    return false;
  return ChordClear(points, request.carrot_base, options_.resume_clear_m) &&
         ChordClear(points, request.goal_base, options_.resume_clear_m);
}

AvoidanceResult SonarAvoidance::Filter(int64_t utime, const AvoidanceRequest& request, double dt_s) {
  const kinematics::Twist& desired = request.desired;
  const kinematics::Twist& current = request.current;
  AvoidanceResult res;
  std::vector<Eigen::Vector2d> points = ObstaclePoints(utime);
  points.insert(points.end(), request.known_points_base.begin(), request.known_points_base.end());
  if (!request.remember_echoes || !request.pose) {
    ClearTrail();
  } else {
    UpdateTrail(utime, *request.pose);
    const std::vector<Eigen::Vector2d> trail = TrailPoints(*request.pose);
    points.insert(points.end(), trail.begin(), trail.end());
  }
  res.num_obstacle_points = static_cast<int>(points.size());
  if (desired.v_mps == 0.0 && desired.omega_radps == 0.0) {
    // The caller wants to stop. Only once the robot stands still does that end a
    // go-around: a desired twist can pass through zero for a tick while it reverses.
    if (current.v_mps == 0.0 && current.omega_radps == 0.0) EndGoAround();
    res.blocked = going_around_;
    res.twist = kinematics::LimitTwist(limits_, current, {}, dt_s);
    return res;
  }

  res.free_distance_m = FreeDistance(points, desired, limits_.max_v_mps * options_.horizon_s);
  const double allowed_mps = AllowedSpeed(res.free_distance_m);
  const double speed_mps = std::abs(desired.v_mps);
  kinematics::Twist target = desired;
  bool obstructed = false;
  if (speed_mps > kTiny && allowed_mps < speed_mps) {
    if (allowed_mps < options_.min_creep_v_mps) {
      target = {};  // stop entirely, no turning on the spot toward the echo either
      obstructed = true;
      res.state = AvoidanceState::kStopped;
    } else {
      const double f = allowed_mps / speed_mps;  // same arc, slower
      target = {desired.v_mps * f, desired.omega_radps * f};
      res.state = AvoidanceState::kSlowing;
    }
  }

  if (obstructed) {
    if (obstructed_since_utime_ < 0) obstructed_since_utime_ = utime;
  } else if (!going_around_) {
    obstructed_since_utime_ = -1;
  }
  res.blocked =
      obstructed_since_utime_ >= 0 && utime - obstructed_since_utime_ >= SecondsToUs(options_.blocked_time_s);
  if (!going_around_ && res.blocked && options_.go_around) {
    going_around_ = true;
    go_around_start_utime_ = utime;
    memory_.clear();
    if (request.pose)
      for (const Eigen::Vector2d& p : Points(utime, true))
        if (p.norm() <= options_.go_around_memory_radius_m) memory_.push_back(*request.pose * p);
  } else if (going_around_ && !obstructed && ResumeOk(WithMemory(points, request), request)) {
    EndGoAround();
    res.blocked = false;
  }
  const std::vector<Eigen::Vector2d> known = going_around_ ? WithMemory(points, request) : points;
  if (going_around_) {
    res.blocked = true;
    kinematics::Twist around;
    const bool timed_out = utime - go_around_start_utime_ > SecondsToUs(options_.go_around_max_s);
    if (!timed_out && BestGoAround(known, request.goal_base, &around)) {
      target = around;
      res.state = AvoidanceState::kGoingAround;
      if (turn_sign_ == 0 && around.omega_radps != 0.0) turn_sign_ = around.omega_radps > 0 ? 1 : -1;
      if (around.v_mps == 0.0) rotated_in_place_rad_ += std::abs(around.omega_radps) * dt_s;
    } else {
      target = {};
      res.state = AvoidanceState::kStopped;
    }
  }
  res.twist = kinematics::LimitTwist(limits_, current, target, dt_s);
  return res;
}

}  // namespace sonarfleet::control
