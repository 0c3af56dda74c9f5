#pragma once
// The fleet server's maps and calibrations.
//
// MapService serves the current map version (signed MAP_MANIFEST at a fixed rate, chunks on
// MAP_REQUEST within a rate limit: a robot that joins late or missed packets just listens)
// and takes uploads from the calibration rig (MAP_UPLOAD_MANIFEST signed by a "rig" key,
// chunks asked for on MAP_UPLOAD_REQUEST and received on MAP_UPLOAD_CHUNK). An upload is
// accepted only as version N+1 (N the current one), correctly signed, fresh, not replayed,
// of sane size, every chunk and the whole payload matching the signed SHA-256s, and
// inflating to width x height cells; then it is stored (core/io/map_store: SQLite + OctoMap)
// before it is served, byte for byte as uploaded. Anything else is counted by reason
// ("upload_<reason>") and the current map stays. With a store, the newest stored version is
// served from construction on, so a restarted server continues where it was.
//
// CalibrationService takes UPLOAD_CALIBRATION (signed by a rig key), stores it, and serves
// each robot's newest calibration on CALIBRATION_<robot_id>, signed by the server, at 1 Hz.
#include <lcm/lcm-cpp.hpp>

#include <map>
#include <memory>
#include <optional>
#include <sonarfleet/calibration_t.hpp>
#include <string>

#include "core/bridge/auth.h"
#include "core/bridge/map_transfer.h"
#include "core/common/counters.h"
#include "core/fleet/map_payload.h"
#include "core/io/map_store.h"

namespace sonarfleet::server {

struct MapServiceOptions {
  double manifest_period_s = 1.0;
  int max_chunks_per_second = 200;  // 200 x 60 kB = 12 MB/s at most
  int32_t chunk_bytes = 60000;      // <= map_chunk_t::MAX_NUM_BYTES
  // Uploads must be signed by a key of role rig in upload_keys (empty: every upload is refused).
  security::Keyring upload_keys;
  bridge::MapReceiverOptions upload;  // signer_role and require_next_version are set by MapService
  io::MapStore* store = nullptr;      // not owned; null: versions live in memory only
};

class MapService {
 public:
  // `signer` (a server key) signs the manifests; null: nothing is served. Loads the newest
  // stored version when options.store is set.
  MapService(lcm::LCM& lcm, bridge::Signer* signer, const MapServiceOptions& options = {});
  // Serves `map` as `version` (>= 1) and stores it, unless the current version is already
  // >= version (a restarted server's stored map wins over --map): returns false then, or
  // when it cannot be stored (counted "store_error").
  bool SetMap(const grid::OccupancyGrid& map, int64_t version, const std::string& description,
              const std::string& source = "--map");
  int64_t version() const { return publisher_.version(); }
  // The map being served (nullptr before the first one).
  const grid::OccupancyGrid* grid() const { return grid_ ? &*grid_ : nullptr; }
  const fleet::MapDescription& description() const { return publisher_.payload().description; }
  // Accepts a completed upload, publishes the manifest when due and the queued chunks
  // within the rate limit.
  void Tick(int64_t utime);
  // Rejected requests and chunks ("malformed", "unknown_map_version", "bad_chunk_index") and
  // rejected uploads ("upload_<reason>", bridge::MapReceiver::rejected()).
  Counters rejected() const;
  // "uploads_accepted", "upload_requests", ...
  const Counters& events() const { return events_; }
  int64_t chunks_sent() const { return publisher_.chunks_sent(); }

 private:
  bool Serve(fleet::MapPayload payload, grid::OccupancyGrid grid, const std::string& source, int64_t utime);

  MapServiceOptions options_;
  bridge::MapPublisher publisher_;
  bridge::MapReceiver uploads_;
  std::optional<grid::OccupancyGrid> grid_;
  Counters rejected_, events_;
  int64_t upload_rejections_seen_ = 0;
  int64_t now_utime_ = 0;
};

struct CalibrationServiceOptions {
  double period_s = 1.0;
  security::Keyring upload_keys;  // rig keys
  security::ReplayGuardOptions replay;
  io::MapStore* store = nullptr;  // not owned; null: calibrations live in memory only
};

class CalibrationService {
 public:
  CalibrationService(lcm::LCM& lcm, bridge::Signer* signer, const CalibrationServiceOptions& options);
  ~CalibrationService();
  void Tick(int64_t utime);
  // The calibration served for `robot_id`, if any.
  const calibration_t* Find(const std::string& robot_id) const;
  size_t size() const { return served_.size(); }
  // Rejected uploads by reason: auth verdicts, "malformed", "bad_robot_id", "old_calibration",
  // "store_error".
  const Counters& rejected() const { return rejected_; }
  const Counters& events() const { return events_; }

 private:
  void OnUpload(const lcm::ReceiveBuffer* rbuf, const std::string& channel);

  lcm::LCM& lcm_;
  bridge::Signer* signer_;
  CalibrationServiceOptions options_;
  bridge::Verifier verifier_;
  lcm::Subscription* subscription_ = nullptr;
  std::map<std::string, calibration_t> served_;
  Counters rejected_, events_;
  int64_t now_utime_ = -1;
  int64_t next_publish_ = 0;
};

}  // namespace sonarfleet::server
