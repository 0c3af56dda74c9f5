#include "core/kinematics/velocity_limits.h"

#include <algorithm>
#include <cmath>

namespace sonarfleet::kinematics {

namespace {
double Approach(double current, double target, double max_step) {
  return current + std::clamp(target - current, -max_step, max_step);
}
}  // namespace

Twist LimitTwist(const MotionLimits& l, const Twist& current, const Twist& target, double dt_s) {
  const double v = std::clamp(target.v_mps, -l.max_v_mps, l.max_v_mps);
  const double w = std::clamp(target.omega_radps, -l.max_omega_radps, l.max_omega_radps);
  return {Approach(current.v_mps, v, l.max_accel_mps2 * dt_s),
          Approach(current.omega_radps, w, l.max_alpha_radps2 * dt_s)};
}

Twist CapForwardSpeed(const Twist& target, double max_v_mps) {
  if (!(max_v_mps > 0.0) || std::abs(target.v_mps) <= max_v_mps) return target;
  const double scale = max_v_mps / std::abs(target.v_mps);
  return {target.v_mps * scale, target.omega_radps * scale};
}

}  // namespace sonarfleet::kinematics
