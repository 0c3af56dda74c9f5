#pragma once
// The turn on the spot a covering drive starts with. The rig's laser sees 240 deg, and a
// survey that drives off from its start never looks behind it: the corner the rig started
// in stayed unmapped (unknown cells, an obstacle to the sonar filter), and a robot started
// there localized in the opposite corner (scripts/demo, r0 at (0.9, 6.4)).
#include "core/kinematics/diff_drive.h"

namespace sonarfleet::navigation {

struct LookAroundOptions {
  double turn_rad = 6.2831853071795862;  // a full turn; 0: none
  double omega_radps = 0.6;              // slow enough for the scan matcher between scans
};

class LookAround {
 public:
  explicit LookAround(const LookAroundOptions& options) : options_(options) {}
  // While turning: true, with the command (turning left on the spot). measured_omega_radps
  // is the robot's yaw rate over the last dt_s (how far it turned counts, not how long it
  // was told to). False once it has turned turn_rad (and from then on).
  bool Step(double measured_omega_radps, double dt_s, kinematics::Twist* command);
  double turned_rad() const { return turned_rad_; }

 private:
  LookAroundOptions options_;
  double turned_rad_ = 0.0;
};

}  // namespace sonarfleet::navigation
