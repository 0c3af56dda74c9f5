#pragma once
// How the localization counts a motion step: its translation plus 0.2 m per radian of
// turning (a robot turning in place sees new surfaces too). The filter's travel gate, the
// rival audit's history and its cadence all count with it.
#include <cmath>

#include "core/geometry/pose2.h"

namespace sonarfleet::localization {

inline double FilterTravel(const geometry::Pose2& delta) {
  return std::hypot(delta.x, delta.y) + 0.2 * std::abs(geometry::NormalizeAngle(delta.theta));
}

}  // namespace sonarfleet::localization
