#include "core/io/map_store.h"

#include <sqlite3.h>

#include <fstream>
#include <iterator>

#include "core/io/octomap_bridge.h"
#include "core/io/sqlite_db.h"
#include "core/io/sqlite_statement.h"

namespace sonarfleet::io {
namespace {

using internal::Statement;

constexpr const char* kMapStoreSchema = R"sql(
CREATE TABLE IF NOT EXISTS map_store_meta (key TEXT PRIMARY KEY, value TEXT NOT NULL);
CREATE TABLE IF NOT EXISTS map_versions (
  version INTEGER PRIMARY KEY, stored_utime INTEGER, resolution REAL, origin_x REAL, origin_y REAL,
  origin_theta REAL, width INTEGER, height INTEGER, raw_bytes INTEGER, sha256 BLOB, description TEXT,
  source TEXT, payload BLOB NOT NULL, octomap_bt BLOB NOT NULL);
CREATE TABLE IF NOT EXISTS calibrations (
  robot_id TEXT, calibrated_utime INTEGER, stored_utime INTEGER, message BLOB NOT NULL,
  PRIMARY KEY (robot_id, calibrated_utime));
)sql";

constexpr const char* kMapColumns =
    "version, stored_utime, resolution, origin_x, origin_y, origin_theta, width, height, raw_bytes, sha256, "
    "description, source, payload";

StoredMap MapFromRow(const Statement& q) {
  StoredMap m;
  fleet::MapDescription& d = m.description;
  d.version = q.ColInt(0);
  m.stored_utime = q.ColInt(1);
  d.geometry.resolution_m = q.ColReal(2);
  d.geometry.origin = {q.ColReal(3), q.ColReal(4), q.ColReal(5)};
  d.geometry.width = static_cast<int>(q.ColInt(6));
  d.geometry.height = static_cast<int>(q.ColInt(7));
  d.raw_bytes = q.ColInt(8);
  const std::vector<uint8_t> sha = q.ColBlob(9);
  if (sha.size() == d.sha256.size()) std::copy(sha.begin(), sha.end(), d.sha256.begin());
  d.description = q.ColText(10);
  m.source = q.ColText(11);
  m.payload = q.ColBlob(12);
  d.compressed_bytes = static_cast<int64_t>(m.payload.size());
  return m;
}

}  // namespace

Result<std::unique_ptr<MapStore>> MapStore::Open(const std::string& path) {
  auto db = internal::OpenStore(path, {"map store", "map_store_meta", kMapStoreSchema, kMapStoreFormatVersion});
  if (!db) return Result<std::unique_ptr<MapStore>>::Failure(db.error());
  return std::unique_ptr<MapStore>(new MapStore(*db, path));
}

MapStore::~MapStore() { sqlite3_close(db_); }

Status MapStore::Exec(const std::string& sql) const { return internal::ExecSql(db_, path_, sql); }

Status MapStore::SaveMap(const fleet::MapDescription& d, const std::vector<uint8_t>& payload,
                         const std::string& source, int64_t utime) {
  const std::string what = path_ + ": map version " + std::to_string(d.version);
  auto grid = fleet::DecodePayload(d, payload);
  if (!grid) return Status::Failure(what + ": " + grid.error());
  auto newest = Newest();
  if (!newest) return Status::Failure(newest.error());
  if (*newest && (*newest)->description.version >= d.version)
    return Status::Failure(what + ": not above the stored version " + std::to_string((*newest)->description.version));
  // The OctoMap of the 2D map (a band of voxels over each cell), at the map's resolution.
  const std::string bt_path = path_ + ".v" + std::to_string(d.version) + ".bt";
  if (auto s = WriteBt(GridToOcTree(*grid, HeightBand{}, d.geometry.resolution_m), bt_path); !s) return s;
  std::ifstream in(bt_path, std::ios::binary);
  const std::vector<uint8_t> bt((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (!in.good() && !in.eof()) return Status::Failure(bt_path + ": cannot read back");

  Statement ins(db_,
                "INSERT INTO map_versions (version, stored_utime, resolution, origin_x, origin_y, origin_theta, width, "
                "height, raw_bytes, sha256, description, source, payload, octomap_bt) "
                "VALUES (?,?,?,?,?,?,?,?,?,?,?,?,?,?)");
  const auto& g = d.geometry;
  ins.Int(1, d.version).Int(2, utime).Real(3, g.resolution_m).Real(4, g.origin.x).Real(5, g.origin.y);
  ins.Real(6, g.origin.theta).Int(7, g.width).Int(8, g.height).Int(9, d.raw_bytes);
  ins.Blob(10, d.sha256.data(), d.sha256.size()).Text(11, d.description).Text(12, source);
  ins.Blob(13, payload.data(), payload.size()).Blob(14, bt.data(), bt.size());
  // One statement is one (autocommit) transaction: all of the version or none of it.
  if (!ins.ok() || ins.Step() != SQLITE_DONE) return Status::Failure(what + ": " + sqlite3_errmsg(db_));
  return OkStatus();
}

Result<std::optional<StoredMap>> MapStore::Newest() const {
  using R = Result<std::optional<StoredMap>>;
  Statement q(db_, (std::string("SELECT ") + kMapColumns + " FROM map_versions ORDER BY version DESC LIMIT 1").c_str());
  if (!q.ok()) return R::Failure(path_ + ": " + sqlite3_errmsg(db_));
  if (q.Step() != SQLITE_ROW) return std::optional<StoredMap>();
  return std::optional<StoredMap>(MapFromRow(q));
}

Result<StoredMap> MapStore::Load(int64_t version) const {
  using R = Result<StoredMap>;
  Statement q(db_, (std::string("SELECT ") + kMapColumns + " FROM map_versions WHERE version = ?").c_str());
  if (!q.ok()) return R::Failure(path_ + ": " + sqlite3_errmsg(db_));
  q.Int(1, version);
  if (q.Step() != SQLITE_ROW) return R::Failure(path_ + ": no map version " + std::to_string(version));
  return MapFromRow(q);
}

Result<std::vector<StoredMapInfo>> MapStore::List() const {
  using R = Result<std::vector<StoredMapInfo>>;
  Statement q(db_,
              "SELECT version, stored_utime, width, height, resolution, length(payload), length(octomap_bt), "
              "description, source FROM map_versions ORDER BY version");
  if (!q.ok()) return R::Failure(path_ + ": " + sqlite3_errmsg(db_));
  std::vector<StoredMapInfo> out;
  while (q.Step() == SQLITE_ROW) {
    StoredMapInfo i;
    i.version = q.ColInt(0);
    i.stored_utime = q.ColInt(1);
    i.width = static_cast<int32_t>(q.ColInt(2));
    i.height = static_cast<int32_t>(q.ColInt(3));
    i.resolution_m = q.ColReal(4);
    i.compressed_bytes = q.ColInt(5);
    i.octomap_bytes = q.ColInt(6);
    i.description = q.ColText(7);
    i.source = q.ColText(8);
    out.push_back(std::move(i));
  }
  return out;
}

Result<std::vector<uint8_t>> MapStore::OctomapBt(int64_t version) const {
  using R = Result<std::vector<uint8_t>>;
  Statement q(db_, "SELECT octomap_bt FROM map_versions WHERE version = ?");
  if (!q.ok()) return R::Failure(path_ + ": " + sqlite3_errmsg(db_));
  q.Int(1, version);
  if (q.Step() != SQLITE_ROW) return R::Failure(path_ + ": no map version " + std::to_string(version));
  return q.ColBlob(0);
}

Status MapStore::SaveCalibration(const StoredCalibration& c) {
  Statement ins(db_,
                "INSERT OR IGNORE INTO calibrations (robot_id, calibrated_utime, stored_utime, message) "
                "VALUES (?,?,?,?)");
  ins.Text(1, c.robot_id).Int(2, c.calibrated_utime).Int(3, c.stored_utime);
  ins.Blob(4, c.message.data(), c.message.size());
  if (!ins.ok() || ins.Step() != SQLITE_DONE)
    return Status::Failure(path_ + ": calibration of " + c.robot_id + ": " + sqlite3_errmsg(db_));
  return OkStatus();
}

Result<std::vector<StoredCalibration>> MapStore::LatestCalibrations() const {
  using R = Result<std::vector<StoredCalibration>>;
  Statement q(db_,
              "SELECT c.robot_id, c.calibrated_utime, c.stored_utime, c.message FROM calibrations c "
              "WHERE c.calibrated_utime = (SELECT MAX(calibrated_utime) FROM calibrations WHERE robot_id = c.robot_id) "
              "ORDER BY c.robot_id");
  if (!q.ok()) return R::Failure(path_ + ": " + sqlite3_errmsg(db_));
  std::vector<StoredCalibration> out;
  while (q.Step() == SQLITE_ROW) out.push_back({q.ColText(0), q.ColInt(1), q.ColInt(2), q.ColBlob(3)});
  return out;
}

}  // namespace sonarfleet::io
