#pragma once
// Velocity and acceleration limits of a differential-drive base.
#include "core/kinematics/diff_drive.h"

namespace sonarfleet::kinematics {

struct MotionLimits {
  double max_v_mps = 0.5;
  double max_omega_radps = 2.0;
  double max_accel_mps2 = 1.0;
  double max_alpha_radps2 = 4.0;
};

// The twist reached after dt_s when driving from `current` towards `target` within the
// limits (targets are clamped to the speed limits first).
Twist LimitTwist(const MotionLimits& limits, const Twist& current, const Twist& target, double dt_s);

// `target` with its forward speed at most max_v_mps (> 0; <= 0: no cap), on the same arc
// (the turn rate scaled alike; turning on the spot is not capped).
Twist CapForwardSpeed(const Twist& target, double max_v_mps);

}  // namespace sonarfleet::kinematics
