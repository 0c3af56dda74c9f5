#include "core/robot/robot_model.h"

#include <algorithm>

namespace sonarfleet::robot {

int SonarRing::num_groups() const {
  int n = 0;
  for (const auto& m : mounts) n = std::max(n, m.group + 1);
  return n;
}

Result<RobotModel> ApplyOffsets(const RobotModel& nominal, const TrueOffsets& offsets) {
  RobotModel truth = nominal;
  truth.kinematics.wheel_radius_left_m *= 1.0 + offsets.wheel_radius_left_pct / 100.0;
  truth.kinematics.wheel_radius_right_m *= 1.0 + offsets.wheel_radius_right_pct / 100.0;
  truth.kinematics.baseline_m *= 1.0 + offsets.baseline_pct / 100.0;
  for (const auto& s : offsets.sonars) {
    auto it = std::find_if(truth.sonar.mounts.begin(), truth.sonar.mounts.end(),
                           [&](const SonarMount& m) { return m.index == s.index; });
    if (it == truth.sonar.mounts.end()) {
      return Result<RobotModel>::Failure("offset for sonar " + std::to_string(s.index) +
                                         " but model '" + nominal.name + "' has no such sonar");
    }
    it->pose = it->pose * s.delta;
  }
  return truth;
}

}  // namespace sonarfleet::robot
