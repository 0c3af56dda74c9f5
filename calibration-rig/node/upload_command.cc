#include "calibration-rig/node/upload_command.h"

#include <cstdio>
#include <lcm/lcm-cpp.hpp>
#include <optional>

#include "core/bridge/map_upload_client.h"
#include "core/bridge/process_support.h"
#include "core/common/flags.h"
#include "core/io/calibration_io.h"
#include "core/io/fleet_key_io.h"
#include "core/io/map_io.h"

namespace sonarfleet::rig {

namespace {
constexpr const char* kUsage =
    "usage: calibration-rig upload --server-key KEYS.yaml [--map MAP.yaml] [--calibration CAL.yaml]\n"
    "       [--description TEXT] [--url URL] [--timeout-s S] [--json]\n"
    "  Proposes MAP.yaml as the fleet server's next map version (signed with the rig key of KEYS.yaml)\n"
    "  and waits until the server's MAP_MANIFEST shows it; likewise the calibration on CALIBRATION_<robot_id>.\n";
}  // namespace

int RunUpload(int argc, char** argv) {
  Flags flags(argc, argv, {"help", "json"});
  if (flags.Has("help")) {
    std::printf("%s", kUsage);
    return 0;
  }
  const std::string key_path = flags.String("server-key", "");
  const std::string map_path = flags.String("map", "");
  const std::string calibration_path = flags.String("calibration", "");
  const std::string url = flags.String("url", "");
  bridge::UploadOptions options;
  options.timeout_s = flags.Double("timeout-s", options.timeout_s);
  const bool json = flags.Bool("json");
  std::string description = flags.String("description", "");
  std::string usage_error = flags.Errors();
  if (usage_error.empty() && key_path.empty()) usage_error = "--server-key is required";
  if (usage_error.empty() && map_path.empty() && calibration_path.empty())
    usage_error = "nothing to upload: give --map and/or --calibration";
  if (usage_error.empty() && !(options.timeout_s > 0)) usage_error = "--timeout-s must be > 0";
  if (!usage_error.empty()) {
    std::fprintf(stderr, "calibration-rig upload: %s\n%s", usage_error.c_str(), kUsage);
    return 2;
  }
  auto keys = io::LoadKeyring(key_path);
  if (!keys) {
    std::fprintf(stderr, "calibration-rig upload: %s\n", keys.error().c_str());
    return 1;
  }
  std::optional<io::RosMap> map;
  if (!map_path.empty()) {
    auto m = io::LoadRosMap(map_path);
    if (!m) {
      std::fprintf(stderr, "calibration-rig upload: %s\n", m.error().c_str());
      return 1;
    }
    map = std::move(*m);
    if (description.empty()) description = "calibration-rig upload of " + map_path;
  }
  std::optional<io::RobotCalibrationRecord> calibration;
  if (!calibration_path.empty()) {
    auto c = io::LoadCalibration(calibration_path);
    if (!c) {
      std::fprintf(stderr, "calibration-rig upload: %s\n", c.error().c_str());
      return 1;
    }
    calibration = std::move(*c);
  }
  lcm::LCM lcm(url);
  if (!lcm.good()) {
    std::fprintf(stderr, "calibration-rig upload: cannot open LCM (url '%s')\n", url.c_str());
    return 1;
  }
  auto& stop = bridge::InstallStopSignalHandlers();
  auto done = bridge::UploadToFleetServer(lcm, *keys, map ? &map->grid : nullptr, description,
                                          calibration ? &*calibration : nullptr, options, &stop);
  if (!done) {
    std::fprintf(stderr, "calibration-rig upload: %s\n", done.error().c_str());
    return 1;
  }
  if (json) {
    std::printf("{\"map_version\": %lld, \"calibrated_utime\": %lld, \"chunks_sent\": %lld, \"seconds\": %.2f}\n",
                static_cast<long long>(done->map_version), static_cast<long long>(done->calibrated_utime),
                static_cast<long long>(done->chunks_sent), done->seconds);
  } else {
    if (map)
      std::printf("map %s is served as version %lld (%lld chunks sent, %.1f s)\n", map_path.c_str(),
                  static_cast<long long>(done->map_version), static_cast<long long>(done->chunks_sent), done->seconds);
    if (calibration)
      std::printf("calibration of %s (calibrated_utime %lld) is served on CALIBRATION_%s\n",
                  calibration->robot_id.c_str(), static_cast<long long>(done->calibrated_utime),
                  calibration->robot_id.c_str());
  }
  return 0;
}

}  // namespace sonarfleet::rig
