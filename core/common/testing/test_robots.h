#pragma once
// Robot models for unit tests.
#include <cmath>

#include "core/robot/robot_model.h"

namespace sonarfleet::testing_support {

// A robot with 8 sonars in a ring of radius 0.15 m, 45 deg apart, alternating groups;
// everything else at the model's defaults.
inline robot::RobotModel EightSonarRing() {
  robot::RobotModel m;
  m.name = "test";
  for (int i = 0; i < 8; ++i) {
    const double a = i * M_PI / 4;
    m.sonar.mounts.push_back({i, {0.15 * std::cos(a), 0.15 * std::sin(a), a}, i % 2});
  }
  return m;
}

}  // namespace sonarfleet::testing_support
