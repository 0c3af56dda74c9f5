#pragma once
// Which LCM type belongs on which sonarfleet channel (lcmtypes/README.md, channel table),
// and whether a buffer decodes as that type.
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace sonarfleet::tools {

// The type name ("sonar_scan_t") expected on channel, or std::nullopt for a channel that
// is not in the table (e.g. "FOO", or "SONAR_bad_id").
std::optional<std::string> ChannelType(const std::string& channel);

// LCM's own "LCM_SELF_TEST" channel (udpm sends it when a process starts): no type, not an error.
inline constexpr const char* kLcmSelfTest = "LCM_SELF_TEST";

// The utime of an encoded top-level sonarfleet message: every such type starts with
// int64_t utime, so it is the big-endian int64 after the 8-byte fingerprint. std::nullopt
// if the buffer is shorter than 16 bytes.
std::optional<int64_t> MessageUtime(const void* data, int size);

// Why data[0, size) does not decode as type_name, or "" if it does. A buffer that decodes
// but leaves bytes over counts as a failure ("N trailing bytes").
std::string DecodeProblem(const std::string& type_name, const void* data, int size);

// Every channel of the table: the global ones, then one per robot kind for robot_id.
std::vector<std::string> TableChannels(const std::string& robot_id);

// A default-constructed message of type_name, encoded (empty for an unknown type).
std::vector<uint8_t> EncodeDefault(const std::string& type_name);

}  // namespace sonarfleet::tools
