#include "core/fleet/map_payload.h"

#include <zlib.h>

#include <algorithm>
#include <cmath>

#include "core/grid/occupancy_percent.h"

namespace sonarfleet::fleet {

MapPayload EncodeMap(const grid::OccupancyGrid& map, int64_t version, const std::string& description,
                     int32_t chunk_bytes) {
  const std::vector<int8_t> cells = grid::ToOccupancyPercent(map);
  uLongf size = compressBound(cells.size());
  std::vector<uint8_t> packed(size);
  const int rc = compress2(packed.data(), &size, reinterpret_cast<const Bytef*>(cells.data()), cells.size(),
                           Z_BEST_COMPRESSION);
  (void)rc;  // compress2 into compressBound bytes cannot fail but for memory
  packed.resize(size);
  MapPayload p;
  MapDescription& d = p.description;
  d.version = version;
  d.geometry = map.geometry();
  d.raw_bytes = static_cast<int64_t>(cells.size());
  d.compressed_bytes = static_cast<int64_t>(packed.size());
  d.description = description;
  return PayloadFromCompressed(d, packed, chunk_bytes);
}

MapPayload PayloadFromCompressed(const MapDescription& description, const std::vector<uint8_t>& packed,
                                 int32_t chunk_bytes) {
  MapPayload p;
  MapDescription& d = p.description;
  d = description;
  d.compressed_bytes = static_cast<int64_t>(packed.size());
  d.chunk_bytes = std::max<int32_t>(1, chunk_bytes);
  d.sha256 = security::Sha256(packed.data(), packed.size());
  d.chunk_sha256.clear();
  for (size_t at = 0; at < packed.size(); at += d.chunk_bytes) {
    const size_t n = std::min<size_t>(d.chunk_bytes, packed.size() - at);
    p.chunks.emplace_back(packed.begin() + at, packed.begin() + at + n);
    d.chunk_sha256.push_back(security::Sha256(p.chunks.back().data(), n));
  }
  return p;
}

std::vector<uint8_t> JoinChunks(const MapPayload& payload) {
  std::vector<uint8_t> packed;
  for (const auto& c : payload.chunks) packed.insert(packed.end(), c.begin(), c.end());
  return packed;
}

Result<grid::OccupancyGrid> DecodePayload(const MapDescription& d, const std::vector<uint8_t>& packed) {
  using R = Result<grid::OccupancyGrid>;
  const security::Digest h = security::Sha256(packed.data(), packed.size());
  if (!security::DigestsEqual(h.data(), d.sha256.data())) return R::Failure("payload SHA-256 mismatch");
  if (d.raw_bytes != static_cast<int64_t>(d.geometry.width) * d.geometry.height || d.raw_bytes <= 0)
    return R::Failure("raw size is not width x height");
  std::vector<int8_t> cells(d.raw_bytes);
  uLongf size = cells.size();
  if (uncompress(reinterpret_cast<Bytef*>(cells.data()), &size, packed.data(), packed.size()) != Z_OK ||
      size != cells.size())
    return R::Failure("payload does not inflate to width x height cells");
  return grid::FromOccupancyPercent(d.geometry, cells);
}

Result<MapAssembler> MapAssembler::Start(const MapDescription& d) {
  using R = Result<MapAssembler>;
  const auto& g = d.geometry;
  if (d.version < 1) return R::Failure("map version must be >= 1");
  if (!(g.resolution_m > 0) || !std::isfinite(g.resolution_m) || g.width <= 0 || g.height <= 0 ||
      g.width > 20000 || g.height > 20000 || !g.origin.IsFinite())
    return R::Failure("bad map geometry");
  if (d.raw_bytes != static_cast<int64_t>(g.width) * g.height) return R::Failure("raw size is not width x height");
  if (d.chunk_bytes <= 0 || d.compressed_bytes <= 0) return R::Failure("bad payload sizes");
  const int64_t chunks = (d.compressed_bytes + d.chunk_bytes - 1) / d.chunk_bytes;
  if (chunks != static_cast<int64_t>(d.chunk_sha256.size())) return R::Failure("chunk count does not match the sizes");
  MapAssembler a(d);
  a.chunks_.resize(chunks);
  a.missing_ = static_cast<int>(chunks);
  return a;
}

bool MapAssembler::Add(int32_t index, const std::vector<uint8_t>& data) {
  if (index < 0 || index >= static_cast<int32_t>(chunks_.size())) return false;
  if (chunks_[index]) return true;  // a repeat
  const int64_t expected = std::min<int64_t>(description_.chunk_bytes,
                                             description_.compressed_bytes - int64_t{index} * description_.chunk_bytes);
  if (static_cast<int64_t>(data.size()) != expected) return false;
  const security::Digest h = security::Sha256(data.data(), data.size());
  if (!security::DigestsEqual(h.data(), description_.chunk_sha256[index].data())) return false;
  chunks_[index] = data;
  --missing_;
  return true;
}

std::vector<int32_t> MapAssembler::Missing() const {
  std::vector<int32_t> m;
  for (size_t i = 0; i < chunks_.size(); ++i)
    if (!chunks_[i]) m.push_back(static_cast<int32_t>(i));
  return m;
}

Result<grid::OccupancyGrid> MapAssembler::Finish() const {
  if (!complete()) return Result<grid::OccupancyGrid>::Failure(std::to_string(missing_) + " chunks missing");
  return DecodePayload(description_, JoinChunks(Payload()));
}

MapPayload MapAssembler::Payload() const {
  MapPayload p;
  if (!complete()) return p;
  p.description = description_;
  for (const auto& c : chunks_) p.chunks.push_back(*c);
  return p;
}

}  // namespace sonarfleet::fleet
