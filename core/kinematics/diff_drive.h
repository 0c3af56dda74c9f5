#pragma once
// Differential-drive kinematics: wheel speeds <-> body twist, exact arc integration,
// and dead reckoning from encoder ticks.
#include <cstdint>

#include "core/geometry/pose2.h"

namespace sonarfleet::kinematics {

struct DiffDriveParams {
  double wheel_radius_left_m = 0.035;
  double wheel_radius_right_m = 0.035;
  double baseline_m = 0.25;  // distance between the wheels' contact points
  int ticks_per_revolution = 1440;
};

struct WheelSpeeds {
  double left_radps = 0.0;
  double right_radps = 0.0;
};

struct Twist {
  double v_mps = 0.0;
  double omega_radps = 0.0;
};

// Wheel angular speeds that realise (v, omega) for the given parameters.
WheelSpeeds ToWheelSpeeds(const DiffDriveParams& p, const Twist& twist);
// Body twist produced by the given wheel angular speeds.
Twist ToTwist(const DiffDriveParams& p, const WheelSpeeds& wheels);

// Moves `pose` along a circular arc of length ds (m) turning by dtheta (rad), in the
// pose's own frame (exact for constant curvature).
geometry::Pose2 IntegrateArc(const geometry::Pose2& pose, double ds_m, double dtheta_rad);

// Moves `pose` by wheel rotations (rad) of the left and right wheel.
geometry::Pose2 IntegrateWheels(const geometry::Pose2& pose, const DiffDriveParams& p,
                                double dphi_left_rad, double dphi_right_rad);

// Dead reckoning from cumulative encoder counts, as the robot's firmware does with its
// nominal parameters.
class TickOdometry {
 public:
  explicit TickOdometry(const DiffDriveParams& params) : params_(params) {}
  // Integrates the motion since the previous call; the first call only latches.
  const geometry::Pose2& Update(int64_t left_ticks, int64_t right_ticks);
  const geometry::Pose2& pose() const { return pose_; }
  void Reset(const geometry::Pose2& pose) { pose_ = pose; }

 private:
  DiffDriveParams params_;
  geometry::Pose2 pose_;
  bool initialized_ = false;
  int64_t last_left_ = 0;
  int64_t last_right_ = 0;
};

}  // namespace sonarfleet::kinematics
