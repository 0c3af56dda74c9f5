#pragma once
// Robot ids name per-robot channels ("SONAR_<id>"), so they are short and contain no
// '_' (a channel then splits unambiguously): [A-Za-z0-9-]{1,32}.
#include <cstddef>
#include <string>

namespace sonarfleet {

inline constexpr std::size_t kMaxRobotIdLength = 32;

inline bool IsValidRobotId(const std::string& robot_id) {
  if (robot_id.empty() || robot_id.size() > kMaxRobotIdLength) return false;
  for (const char c : robot_id) {
    const bool ok = (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '-';
    if (!ok) return false;
  }
  return true;
}

}  // namespace sonarfleet
