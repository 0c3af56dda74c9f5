#include "core/control/stuck_detector.h"

#include <cmath>

namespace sonarfleet::control {

kinematics::Twist RecoveryHint::CommandAt(double elapsed_s) const {
  if (elapsed_s < 0.0) return {};
  if (elapsed_s < backup_duration_s) return backup;
  if (elapsed_s < duration_s()) return rotate;
  return {};
}

void StuckDetector::Reset() {
  has_reference_ = false;
  no_progress_s_ = 0.0;
  stuck_ = false;
  last_moving_command_ = {};
}

bool StuckDetector::Update(int64_t utime, const kinematics::Twist& commanded,
                           const geometry::Pose2& odom_pose) {
  const bool asks_motion = std::abs(commanded.v_mps) >= options_.min_command_v_mps ||
                           std::abs(commanded.omega_radps) >= options_.min_command_omega_radps;
  const bool progressed =
      has_reference_ &&
      ((odom_pose.translation() - reference_.translation()).norm() >= options_.min_translation_m ||
       std::abs(geometry::NormalizeAngle(odom_pose.theta - reference_.theta)) >= options_.min_rotation_rad);
  if (!has_reference_ || !asks_motion || progressed) {
    // Standing still on purpose, or moving: the window restarts here.
    has_reference_ = true;
    reference_ = odom_pose;
    reference_utime_ = utime;
    no_progress_s_ = 0.0;
    stuck_ = false;
    if (asks_motion) last_moving_command_ = commanded;
    return stuck_;
  }
  last_moving_command_ = commanded;
  no_progress_s_ = (utime - reference_utime_) * 1e-6;
  if (no_progress_s_ >= options_.window_s) stuck_ = true;
  return stuck_;
}

RecoveryHint StuckDetector::Hint() const {
  RecoveryHint h;
  const double back_sign = last_moving_command_.v_mps < 0.0 ? 1.0 : -1.0;
  const double turn_sign = last_moving_command_.omega_radps < 0.0 ? -1.0 : 1.0;
  h.backup = {back_sign * options_.backup_v_mps, 0.0};
  h.backup_duration_s =
      options_.backup_v_mps > 0.0 ? options_.backup_distance_m / options_.backup_v_mps : 0.0;
  h.rotate = {0.0, turn_sign * options_.rotate_omega_radps};
  h.rotate_duration_s =
      options_.rotate_omega_radps > 0.0 ? options_.rotate_angle_rad / options_.rotate_omega_radps : 0.0;
  return h;
}

}  // namespace sonarfleet::control
