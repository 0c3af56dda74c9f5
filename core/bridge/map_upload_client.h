#pragma once
// The uploading side of the fleet server's map and calibration uploads (calibration-rig
// upload, fleetctl map upload): proposes the map as the version after the server's current
// one on MAP_UPLOAD_MANIFEST (signed by a rig key), answers the server's MAP_UPLOAD_REQUEST
// with chunks, repeats the signed calibration on UPLOAD_CALIBRATION, and returns when the
// server's MAP_MANIFEST shows that version with this payload's SHA-256 and CALIBRATION_<id>
// shows the calibration's calibrated_utime. Runs on the fleet's clock: a simulator's
// SIM_CLOCK when one is heard, else the wall clock.
#include <lcm/lcm-cpp.hpp>

#include <atomic>
#include <cstdint>
#include <optional>
#include <string>

#include "core/common/result.h"
#include "core/grid/occupancy_grid.h"
#include "core/io/calibration_io.h"
#include "core/security/keyring.h"

namespace sonarfleet::bridge {

struct UploadOptions {
  double timeout_s = 60.0;   // wall seconds until the server must show the upload
  double listen_s = 1.5;     // wall seconds to hear the server's current version first
  double calibration_period_s = 1.0;
  int max_chunks_per_second = 200;
  int32_t chunk_bytes = 60000;
};

struct UploadOutcome {
  int64_t map_version = 0;          // the version the server serves the map under (0: no map sent)
  int64_t calibrated_utime = 0;     // acknowledged calibration (0: none sent)
  int64_t chunks_sent = 0;
  double seconds = 0.0;             // wall time until acknowledged
};

// `keys` must hold a rig key (signs) and should hold the server key (then the server's
// acknowledgements are checked too). Either of `map` and `calibration` may be null. Fails
// on timeout naming what the server did not show, or when stopped.
Result<UploadOutcome> UploadToFleetServer(lcm::LCM& lcm, const security::Keyring& keys,
                                          const grid::OccupancyGrid* map, const std::string& description,
                                          const io::RobotCalibrationRecord* calibration,
                                          const UploadOptions& options = {},
                                          const std::atomic<bool>* stop = nullptr);

}  // namespace sonarfleet::bridge
