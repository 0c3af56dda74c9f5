#pragma once
// fleet-agent --replay: localization re-run offline on a recorded LCM log (from the
// simulator, lcm-logger or carmen2lcm --virtual-sonar), from a uniform prior, with the
// same SonarLocalizer as the live agent. Deterministic for a seed: writes one line per
// filter update, `timestamp x y theta localized` (s, m, m, rad, 0/1), unless the path is
// empty. The filter starts at the first message at or after `start_utime` (earlier ones
// are skipped: a start offset into the log). With `initial_pose` the filter starts around
// it (tracking: 0.1 m / 3 deg) instead of from the uniform prior.
#include <optional>
#include <string>
#include <vector>

#include "core/common/counters.h"
#include "core/common/result.h"
#include "core/geometry/pose2.h"
#include "core/localization/sonar_localizer.h"

namespace sonarfleet::agents {

struct ReplayUpdate {
  int64_t utime = 0;
  geometry::Pose2 pose;
  bool localized = false;
};

struct ReplayStats {
  int64_t events = 0;
  int64_t updates = 0;
  int64_t localized_updates = 0;
  Counters rejected;  // undecodable or malformed messages, by reason
  std::vector<ReplayUpdate> trajectory;  // what the file gets, in memory
};

Result<ReplayStats> ReplayLocalization(const std::string& log_path, const std::string& robot_id,
                                       std::shared_ptr<const localization::SonarRangeTable> table,
                                       const robot::RobotModel& model,
                                       const localization::SonarLocalizerOptions& options, uint64_t seed,
                                       const std::string& trajectory_path, int64_t start_utime = 0,
                                       const std::optional<geometry::Pose2>& initial_pose = std::nullopt);

}  // namespace sonarfleet::agents
