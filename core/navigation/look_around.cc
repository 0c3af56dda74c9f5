#include "core/navigation/look_around.h"

#include <cmath>

namespace sonarfleet::navigation {

bool LookAround::Step(double measured_omega_radps, double dt_s, kinematics::Twist* command) {
  if (std::isfinite(measured_omega_radps) && dt_s > 0.0) turned_rad_ += std::abs(measured_omega_radps) * dt_s;
  if (turned_rad_ >= options_.turn_rad) return false;
  *command = {0.0, options_.omega_radps};
  return true;
}

}  // namespace sonarfleet::navigation
