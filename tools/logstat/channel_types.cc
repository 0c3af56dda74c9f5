#include "tools/logstat/channel_types.h"

#include <sonarfleet/all_types.h>

#include <cstring>
#include <map>

#include "core/bridge/channels.h"

namespace sonarfleet::tools {
namespace {

namespace ch = bridge::channels;

const std::map<std::string, std::string>& GlobalTypes() {
  static const std::map<std::string, std::string> m = {
      {ch::kSimClock, "sim_clock_t"},          {ch::kSimEvent, "sim_event_t"},
      {ch::kHeartbeat, "heartbeat_t"},         {ch::kMapManifest, "map_manifest_t"},
      {ch::kMapChunk, "map_chunk_t"},          {ch::kMapRequest, "map_request_t"},
      {ch::kMapUploadManifest, "map_manifest_t"}, {ch::kMapUploadChunk, "map_chunk_t"},
      {ch::kMapUploadRequest, "map_request_t"}, {ch::kTaskSubmit, "task_t"},
      {ch::kTaskCommand, "task_command_t"},    {ch::kTaskStatus, "task_status_t"},
      {ch::kCalibrationUpload, "calibration_t"}};
  return m;
}

const std::map<std::string, std::string>& KindTypes() {
  static const std::map<std::string, std::string> m = {
      {ch::kind::kOdometry, "odometry_t"},        {ch::kind::kSonar, "sonar_scan_t"},
      {ch::kind::kLaser, "laser_scan_t"},         {ch::kind::kGroundTruth, "ground_truth_t"},
      {ch::kind::kDrive, "drive_command_t"},      {ch::kind::kStatus, "robot_status_t"},
      {ch::kind::kPath, "path_t"},                {ch::kind::kParticles, "particle_cloud_t"},
      {ch::kind::kDirective, "robot_directive_t"}, {ch::kind::kCalibration, "calibration_t"},
      {ch::kind::kRobotInfo, "robot_info_t"},     {ch::kind::kInitialPose, "initial_pose_t"}};
  return m;
}

template <typename T>
std::string Problem(const void* data, int size) {
  T msg;
  const int used = msg.decode(data, 0, size);
  if (used < 0) return std::to_string(size) + " bytes do not decode as " + T::getTypeName();
  if (used != size) return std::to_string(size - used) + " trailing bytes after a " + T::getTypeName();
  return "";
}

}  // namespace

std::optional<std::string> ChannelType(const std::string& channel) {
  if (auto it = GlobalTypes().find(channel); it != GlobalTypes().end()) return it->second;
  for (const auto& [kind, type] : KindTypes())
    if (ch::RobotIdFromChannel(kind.c_str(), channel)) return type;
  return std::nullopt;
}

std::optional<int64_t> MessageUtime(const void* data, int size) {
  if (data == nullptr || size < 16) return std::nullopt;
  const auto* b = static_cast<const uint8_t*>(data) + 8;
  uint64_t v = 0;
  for (int i = 0; i < 8; ++i) v = (v << 8) | b[i];
  return static_cast<int64_t>(v);
}

std::string DecodeProblem(const std::string& type_name, const void* data, int size) {
#define SF_DECODE_CASE(T) \
  if (type_name == #T) return Problem<T>(data, size);
  SONARFLEET_FOR_EACH_LCM_TYPE(SF_DECODE_CASE)
#undef SF_DECODE_CASE
  return "unknown type " + type_name;
}

std::vector<std::string> TableChannels(const std::string& robot_id) {
  std::vector<std::string> out(ch::kAllGlobal.begin(), ch::kAllGlobal.end());
  for (const char* kind : ch::kAllRobotKinds) out.push_back(ch::RobotChannel(kind, robot_id));
  return out;
}

std::vector<uint8_t> EncodeDefault(const std::string& type_name) {
#define SF_ENCODE_CASE(T)                                          \
  if (type_name == #T) {                                           \
    const T msg{};                                                 \
    std::vector<uint8_t> buf(msg.getEncodedSize());                \
    msg.encode(buf.data(), 0, static_cast<int>(buf.size()));       \
    return buf;                                                    \
  }
  SONARFLEET_FOR_EACH_LCM_TYPE(SF_ENCODE_CASE)
#undef SF_ENCODE_CASE
  return {};
}

}  // namespace sonarfleet::tools
