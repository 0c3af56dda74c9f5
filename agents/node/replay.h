#pragma once
// fleet-agent --replay: localization re-run offline on a recorded LCM log (from the
// simulator, lcm-logger or carmen2lcm --virtual-sonar), from a uniform prior, with the
// same SonarLocalizer as the live agent. Deterministic for a seed: writes one line per
// filter update, `timestamp x y theta localized` (s, m, m, rad, 0/1).
#include <string>

#include "core/common/counters.h"
#include "core/common/result.h"
#include "core/localization/sonar_localizer.h"

namespace sonarfleet::agents {

struct ReplayStats {
  int64_t events = 0;
  int64_t updates = 0;
  int64_t localized_updates = 0;
  Counters rejected;  // undecodable or malformed messages, by reason
};

Result<ReplayStats> ReplayLocalization(const std::string& log_path, const std::string& robot_id,
                                       std::shared_ptr<const localization::SonarRangeTable> table,
                                       const robot::RobotModel& model,
                                       const localization::SonarLocalizerOptions& options, uint64_t seed,
                                       const std::string& trajectory_path);

}  // namespace sonarfleet::agents
