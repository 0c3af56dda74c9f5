#include "core/calibration/calibration_manoeuvre.h"

#include <algorithm>
#include <cmath>

namespace sonarfleet::calibration {

CalibrationManoeuvre::CalibrationManoeuvre(std::vector<ManoeuvreStep> steps, const ManoeuvreOptions& options)
    : steps_(std::move(steps)), options_(options) {}

double CalibrationManoeuvre::progress() const {
  return steps_.empty() ? 1.0 : double(std::min(step_, steps_.size())) / double(steps_.size());
}

void CalibrationManoeuvre::Next() {
  ++step_;
  started_ = false;
}

kinematics::Twist CalibrationManoeuvre::Command(const geometry::Pose2& pose, double dt_s) {
  while (!done()) {
    const ManoeuvreStep& s = steps_[step_];
    if (!started_) {
      started_ = true;
      turned_rad_ = 0.0;
      last_theta_ = pose.theta;
      paused_s_ = 0.0;
      facing_ = false;
    }
    switch (s.kind) {
      case ManoeuvreStep::Kind::kPause:
        paused_s_ += dt_s;
        if (paused_s_ >= s.duration_s) {
          Next();
          continue;
        }
        return {};
      case ManoeuvreStep::Kind::kTurn: {
        turned_rad_ += geometry::NormalizeAngle(pose.theta - last_theta_);
        last_theta_ = pose.theta;
        const double left = s.turn_rad - turned_rad_;
        if (left * (s.turn_rad >= 0 ? 1.0 : -1.0) <= 0.0) {
          Next();
          continue;
        }
        // Slow down for the last bit so the turn ends near its target.
        const double w = std::min(options_.turn_omega_radps, std::max(0.2, 2.0 * std::abs(left)));
        return {0.0, left > 0 ? w : -w};
      }
      case ManoeuvreStep::Kind::kGoTo: {
        const Eigen::Vector2d d = s.goal - pose.translation();
        const double dist = d.norm();
        if (dist < options_.goal_tolerance_m) {
          Next();
          continue;
        }
        const double err = geometry::NormalizeAngle(std::atan2(d.y(), d.x()) - pose.theta);
        if (!facing_ && std::abs(err) > options_.heading_tolerance_rad) {
          const double w = std::min(options_.turn_omega_radps, std::max(0.2, 2.0 * std::abs(err)));
          return {0.0, err > 0 ? w : -w};
        }
        facing_ = true;
        if (std::abs(err) > 0.5) facing_ = false;  // way off (pushed): turn first again
        const double v = std::min(options_.max_v_mps, 1.0 * dist) * std::max(0.0, std::cos(err));
        return {v, options_.heading_gain * err};
      }
    }
  }
  return {};
}

std::vector<ManoeuvreStep> RoomManoeuvre(const Eigen::Vector2d& min, const Eigen::Vector2d& max, double margin_m) {
  using K = ManoeuvreStep::Kind;
  auto turn = [](double rad) { return ManoeuvreStep{K::kTurn, rad, Eigen::Vector2d::Zero(), 0.0}; };
  auto go = [](double x, double y) { return ManoeuvreStep{K::kGoTo, 0.0, Eigen::Vector2d(x, y), 0.0}; };
  auto pause = [](double s) { return ManoeuvreStep{K::kPause, 0.0, Eigen::Vector2d::Zero(), s}; };
  const Eigen::Vector2d c = 0.5 * (min + max);
  const double x0 = min.x() + margin_m, x1 = max.x() - margin_m;
  const double y0 = min.y() + margin_m, y1 = max.y() - margin_m;
  std::vector<ManoeuvreStep> s = {pause(1.0), go(c.x(), c.y()), turn(4 * M_PI), turn(-4 * M_PI)};
  const std::vector<Eigen::Vector2d> corners = {{x0, y0}, {x1, y0}, {x1, y1}, {x0, y1}};
  for (int round = 0; round < 2; ++round) {
    // Round one counter-clockwise through all four corners back to the first, round two
    // clockwise from there.
    for (int k = round; k < 5; ++k) {
      const Eigen::Vector2d& p = corners[round == 0 ? k % 4 : (4 - k) % 4];
      s.push_back(go(p.x(), p.y()));
      s.push_back(turn(round == 0 ? 2 * M_PI : -2 * M_PI));
    }
  }
  s.push_back(go(c.x(), c.y()));
  s.push_back(pause(1.0));
  return s;
}

}  // namespace sonarfleet::calibration
