#include "core/kinematics/diff_drive.h"

#include <cmath>

namespace sonarfleet::kinematics {

WheelSpeeds ToWheelSpeeds(const DiffDriveParams& p, const Twist& t) {
  const double half_b = 0.5 * p.baseline_m;
  return {(t.v_mps - half_b * t.omega_radps) / p.wheel_radius_left_m,
          (t.v_mps + half_b * t.omega_radps) / p.wheel_radius_right_m};
}

Twist ToTwist(const DiffDriveParams& p, const WheelSpeeds& w) {
  const double vl = w.left_radps * p.wheel_radius_left_m;
  const double vr = w.right_radps * p.wheel_radius_right_m;
  return {0.5 * (vl + vr), (vr - vl) / p.baseline_m};
}

geometry::Pose2 IntegrateArc(const geometry::Pose2& pose, double ds, double dtheta) {
  double dx, dy;
  if (std::abs(dtheta) < 1e-9) {
    dx = ds;
    dy = 0.5 * ds * dtheta;
  } else {
    const double r = ds / dtheta;
    const double h = std::sin(0.5 * dtheta);
    dx = r * std::sin(dtheta);
    dy = r * 2.0 * h * h;  // r (1 - cos), without cancellation for tiny turns
  }
  return pose * geometry::Pose2(dx, dy, dtheta);
}

geometry::Pose2 IntegrateWheels(const geometry::Pose2& pose, const DiffDriveParams& p,
                                double dphi_left, double dphi_right) {
  const double sl = dphi_left * p.wheel_radius_left_m;
  const double sr = dphi_right * p.wheel_radius_right_m;
  return IntegrateArc(pose, 0.5 * (sl + sr), (sr - sl) / p.baseline_m);
}

const geometry::Pose2& TickOdometry::Update(int64_t left, int64_t right) {
  if (initialized_) {
    const double rad_per_tick = 2.0 * M_PI / params_.ticks_per_revolution;
    pose_ = IntegrateWheels(pose_, params_, (left - last_left_) * rad_per_tick,
                            (right - last_right_) * rad_per_tick);
  }
  initialized_ = true;
  last_left_ = left;
  last_right_ = right;
  return pose_;
}

}  // namespace sonarfleet::kinematics
