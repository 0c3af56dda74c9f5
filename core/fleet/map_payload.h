#pragma once
// A map version as it travels (map_manifest_t + map_chunk_t, lcmtypes/): the grid's
// cells as int8 percent (-1 unknown; nav_msgs/OccupancyGrid), zlib-compressed, cut into
// chunks, with the SHA-256 of the whole payload and of every chunk so a receiver drops a
// corrupt or forged chunk on arrival. Pure; the LCM conversion is in core/bridge.
#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "core/common/result.h"
#include "core/grid/occupancy_grid.h"
#include "core/security/hmac_sha256.h"

namespace sonarfleet::fleet {

struct MapDescription {
  int64_t version = 0;
  grid::GridGeometry geometry;
  int64_t raw_bytes = 0;
  int64_t compressed_bytes = 0;
  int32_t chunk_bytes = 0;
  security::Digest sha256{};
  std::vector<security::Digest> chunk_sha256;
  std::string description;
};

struct MapPayload {
  MapDescription description;
  std::vector<std::vector<uint8_t>> chunks;
};

// Cells below 0 (unknown) stay -1; others become round(100 * p).
MapPayload EncodeMap(const grid::OccupancyGrid& map, int64_t version, const std::string& description,
                     int32_t chunk_bytes = 60000);

// The payload of `d` (its version, geometry, raw_bytes and description are kept) from the
// compressed bytes as they travel, cut into chunks of chunk_bytes: sizes and hashes are
// recomputed. How a stored or uploaded payload is served again byte for byte, so the
// manifest's sha256 stays the one the uploader signed.
MapPayload PayloadFromCompressed(const MapDescription& d, const std::vector<uint8_t>& packed,
                                 int32_t chunk_bytes = 60000);

// The compressed bytes of a payload, chunks joined.
std::vector<uint8_t> JoinChunks(const MapPayload& payload);

// The grid a compressed payload stands for: checks the whole SHA-256 and that it inflates to
// exactly raw_bytes = width x height cells; the failure says which.
Result<grid::OccupancyGrid> DecodePayload(const MapDescription& d, const std::vector<uint8_t>& packed);

// Collects chunks of one version; verifies each on arrival and the whole at the end.
class MapAssembler {
 public:
  // Fails on a description that cannot be right (sizes, counts, geometry).
  static Result<MapAssembler> Start(const MapDescription& description);
  // False (and the chunk is dropped) when the index is out of range or the hash differs.
  bool Add(int32_t index, const std::vector<uint8_t>& data);
  bool complete() const { return missing_ == 0; }
  std::vector<int32_t> Missing() const;
  // The grid, once complete and the whole payload's hash and size match.
  Result<grid::OccupancyGrid> Finish() const;
  // The payload as received (chunks as they came), once complete; empty before.
  MapPayload Payload() const;
  const MapDescription& description() const { return description_; }

 private:
  explicit MapAssembler(MapDescription d) : description_(std::move(d)) {}
  MapDescription description_;
  std::vector<std::optional<std::vector<uint8_t>>> chunks_;
  int missing_ = 0;
};

}  // namespace sonarfleet::fleet
