#include "core/bridge/channels.h"

#include <cassert>
#include <cstring>

namespace sonarfleet::bridge::channels {

std::string RobotChannel(const char* kind, const std::string& robot_id) {
  assert(IsValidRobotId(robot_id));
  return std::string(kind) + "_" + robot_id;
}

std::string Odometry(const std::string& robot_id) {
  return RobotChannel(kind::kOdometry, robot_id);
}
std::string Sonar(const std::string& robot_id) { return RobotChannel(kind::kSonar, robot_id); }
std::string Laser(const std::string& robot_id) { return RobotChannel(kind::kLaser, robot_id); }
std::string GroundTruth(const std::string& robot_id) {
  return RobotChannel(kind::kGroundTruth, robot_id);
}
std::string Drive(const std::string& robot_id) { return RobotChannel(kind::kDrive, robot_id); }
std::string Status(const std::string& robot_id) { return RobotChannel(kind::kStatus, robot_id); }
std::string Path(const std::string& robot_id) { return RobotChannel(kind::kPath, robot_id); }
std::string Particles(const std::string& robot_id) {
  return RobotChannel(kind::kParticles, robot_id);
}
std::string Directive(const std::string& robot_id) {
  return RobotChannel(kind::kDirective, robot_id);
}
std::string Calibration(const std::string& robot_id) {
  return RobotChannel(kind::kCalibration, robot_id);
}
std::string RobotInfo(const std::string& robot_id) {
  return RobotChannel(kind::kRobotInfo, robot_id);
}
std::string InitialPose(const std::string& robot_id) {
  return RobotChannel(kind::kInitialPose, robot_id);
}

// Kinds are uppercase letters and '_' only, so they need no regex escaping.
std::string RobotRegex(const char* kind) { return std::string(kind) + "_.*"; }

std::optional<std::string> RobotIdFromChannel(const char* kind, const std::string& channel) {
  const std::size_t n = std::strlen(kind);
  if (channel.size() <= n + 1 || channel.compare(0, n, kind) != 0 || channel[n] != '_') {
    return std::nullopt;
  }
  std::string robot_id = channel.substr(n + 1);
  if (!IsValidRobotId(robot_id)) return std::nullopt;
  return robot_id;
}

}  // namespace sonarfleet::bridge::channels
