#pragma once
// The fleet server's map versions and robot calibrations in SQLite (an embedded real
// database), with the rules of task_store.h: WAL mode, synchronous=FULL, one transaction per
// change, so an accepted map or calibration survives a kill -9 and a half-written one is
// never seen. It may share its file with the TaskStore (its own tables and meta table).
//
// A map version keeps the compressed payload exactly as it was served (so a restarted
// server announces the same sha256) and the OctoMap .bt of it (octovis / octomap_server),
// which is also written next to the database as <db>.v<N>.bt.
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "core/common/result.h"
#include "core/fleet/map_payload.h"

struct sqlite3;

namespace sonarfleet::io {

inline constexpr int kMapStoreFormatVersion = 1;

struct StoredMap {
  // version, geometry, raw_bytes, compressed_bytes, sha256, description; chunking is the
  // server's (fleet::PayloadFromCompressed).
  fleet::MapDescription description;
  std::vector<uint8_t> payload;  // compressed, as served
  int64_t stored_utime = 0;      // us, when it was accepted
  std::string source;            // who sent it: "--map FILE", "upload key 3", ...
};

struct StoredMapInfo {
  int64_t version = 0;
  int64_t stored_utime = 0;
  int32_t width = 0, height = 0;
  double resolution_m = 0.0;
  int64_t compressed_bytes = 0;
  int64_t octomap_bytes = 0;
  std::string description, source;
};

// A calibration as the server received it: the message bytes (the caller's encoding;
// core/io does not know LCM), identified by robot and calibrated_utime.
struct StoredCalibration {
  std::string robot_id;
  int64_t calibrated_utime = 0;
  int64_t stored_utime = 0;
  std::vector<uint8_t> message;
};

class MapStore {
 public:
  // Opens or creates the database; fails on a file that is not SQLite or of another map
  // store format version, naming the file.
  static Result<std::unique_ptr<MapStore>> Open(const std::string& path);
  ~MapStore();
  MapStore(const MapStore&) = delete;
  MapStore& operator=(const MapStore&) = delete;

  // Stores a new version with its OctoMap (built here from the payload's grid); fails, and
  // stores nothing, when the version is not above every stored one, the payload does not
  // decode to its description, or the database cannot be written.
  Status SaveMap(const fleet::MapDescription& description, const std::vector<uint8_t>& payload,
                 const std::string& source, int64_t utime);
  // The highest stored version, std::nullopt when none (or an error).
  Result<std::optional<StoredMap>> Newest() const;
  Result<StoredMap> Load(int64_t version) const;
  Result<std::vector<StoredMapInfo>> List() const;
  // The .bt bytes stored with `version`.
  Result<std::vector<uint8_t>> OctomapBt(int64_t version) const;

  // Stores a calibration; storing the same (robot, calibrated_utime) again is a no-op.
  Status SaveCalibration(const StoredCalibration& calibration);
  // The newest calibration of each robot (by calibrated_utime), ordered by robot id.
  Result<std::vector<StoredCalibration>> LatestCalibrations() const;

  const std::string& path() const { return path_; }

 private:
  MapStore(sqlite3* db, std::string path) : db_(db), path_(std::move(path)) {}
  Status Exec(const std::string& sql) const;
  sqlite3* db_;
  std::string path_;
};

}  // namespace sonarfleet::io
