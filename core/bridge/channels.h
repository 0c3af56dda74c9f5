// LCM channel names of the whole system. lcmtypes/README.md has the table of who
// publishes and subscribes what, at which rate.
//
// Global channels are fixed uppercase names. Per-robot channels are
// "<KIND>_<robot_id>", e.g. "SONAR_r0"; robot ids contain no '_', so a channel
// splits unambiguously at its last underscore.
#pragma once

#include <array>
#include <cstddef>
#include <optional>
#include <string>

#include "core/common/robot_id.h"

namespace sonarfleet::bridge::channels {

// Global channels.
inline constexpr const char* kSimClock = "SIM_CLOCK";                     // sim_clock_t
inline constexpr const char* kSimEvent = "SIM_EVENT";                     // sim_event_t
inline constexpr const char* kHeartbeat = "HEARTBEAT";                    // heartbeat_t
inline constexpr const char* kMapManifest = "MAP_MANIFEST";               // map_manifest_t
inline constexpr const char* kMapChunk = "MAP_CHUNK";                     // map_chunk_t
inline constexpr const char* kMapRequest = "MAP_REQUEST";                 // map_request_t
inline constexpr const char* kMapUploadManifest = "MAP_UPLOAD_MANIFEST";  // map_manifest_t
inline constexpr const char* kMapUploadChunk = "MAP_UPLOAD_CHUNK";        // map_chunk_t
inline constexpr const char* kMapUploadRequest = "MAP_UPLOAD_REQUEST";    // map_request_t
inline constexpr const char* kTaskSubmit = "TASK_SUBMIT";                 // task_t
inline constexpr const char* kTaskCommand = "TASK_COMMAND";               // task_command_t
inline constexpr const char* kTaskStatus = "TASK_STATUS";                 // task_status_t
// Not "CALIBRATION_UPLOAD": that is the CALIBRATION channel of a robot "UPLOAD" and
// RobotRegex(kind::kCalibration) would match it. No global channel starts with "<kind>_".
inline constexpr const char* kCalibrationUpload = "UPLOAD_CALIBRATION";  // calibration_t

inline constexpr std::array<const char*, 13> kAllGlobal = {
    kSimClock,    kSimEvent,          kHeartbeat,        kMapManifest,      kMapChunk,
    kMapRequest,  kMapUploadManifest, kMapUploadChunk,   kMapUploadRequest, kTaskSubmit,
    kTaskCommand, kTaskStatus,        kCalibrationUpload};

// The three channels of one map transfer (lcmtypes/README.md, "Map download and upload"):
// the signed manifest, the chunks, and the requests for missing chunks.
struct MapTransferChannels {
  const char* manifest;
  const char* chunk;
  const char* request;
};
// Server -> robots (manifest signed by a server key).
inline constexpr MapTransferChannels kMapDownload = {kMapManifest, kMapChunk, kMapRequest};
// Rig -> server (manifest signed by a rig key).
inline constexpr MapTransferChannels kMapUpload = {kMapUploadManifest, kMapUploadChunk, kMapUploadRequest};

// Kinds of per-robot channels: the part before "_<robot_id>".
namespace kind {
inline constexpr const char* kOdometry = "ODOM";             // odometry_t
inline constexpr const char* kSonar = "SONAR";               // sonar_scan_t
inline constexpr const char* kLaser = "LASER";               // laser_scan_t
inline constexpr const char* kGroundTruth = "GROUND_TRUTH";  // ground_truth_t
inline constexpr const char* kDrive = "DRIVE";               // drive_command_t
inline constexpr const char* kStatus = "STATUS";             // robot_status_t
inline constexpr const char* kPath = "PATH";                 // path_t
inline constexpr const char* kParticles = "PARTICLES";       // particle_cloud_t
inline constexpr const char* kDirective = "DIRECTIVE";       // robot_directive_t
inline constexpr const char* kCalibration = "CALIBRATION";   // calibration_t
inline constexpr const char* kRobotInfo = "ROBOT_INFO";      // robot_info_t
inline constexpr const char* kInitialPose = "INITIAL_POSE";  // initial_pose_t
}  // namespace kind

inline constexpr std::array<const char*, 12> kAllRobotKinds = {
    kind::kOdometry,  kind::kSonar,       kind::kLaser,     kind::kGroundTruth,
    kind::kDrive,     kind::kStatus,      kind::kPath,      kind::kParticles,
    kind::kDirective, kind::kCalibration, kind::kRobotInfo, kind::kInitialPose};

// True iff robot_id matches [A-Za-z0-9-]{1,32} (core/common/robot_id.h). Ids come
// from configuration and from messages: check them there, before building channel names.
using sonarfleet::IsValidRobotId;
using sonarfleet::kMaxRobotIdLength;

// "<kind>_<robot_id>". robot_id must be valid (asserted).
std::string RobotChannel(const char* kind, const std::string& robot_id);

std::string Odometry(const std::string& robot_id);     // "ODOM_r0"
std::string Sonar(const std::string& robot_id);        // "SONAR_r0"
std::string Laser(const std::string& robot_id);        // "LASER_r0"
std::string GroundTruth(const std::string& robot_id);  // "GROUND_TRUTH_r0"
std::string Drive(const std::string& robot_id);        // "DRIVE_r0"
std::string Status(const std::string& robot_id);       // "STATUS_r0"
std::string Path(const std::string& robot_id);         // "PATH_r0"
std::string Particles(const std::string& robot_id);    // "PARTICLES_r0"
std::string Directive(const std::string& robot_id);    // "DIRECTIVE_r0"
std::string Calibration(const std::string& robot_id);  // "CALIBRATION_r0"
std::string RobotInfo(const std::string& robot_id);    // "ROBOT_INFO_r0"
std::string InitialPose(const std::string& robot_id);  // "INITIAL_POSE_r0"

// Regular expression for lcm::LCM::subscribe() matching kind's channel of every
// robot, e.g. "SONAR_.*". LCM anchors it (^...$). It matches channels with
// invalid ids too: a handler gets the id with RobotIdFromChannel() and counts
// a std::nullopt as a rejected input.
std::string RobotRegex(const char* kind);

// The robot id of channel "<kind>_<robot_id>", or std::nullopt if channel is not
// of that kind or the id is not valid.
std::optional<std::string> RobotIdFromChannel(const char* kind, const std::string& channel);

}  // namespace sonarfleet::bridge::channels
