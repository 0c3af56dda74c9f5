#include "core/bridge/map_conversions.h"

#include <cmath>
#include <cstring>

#include "core/bridge/sensor_conversions.h"

namespace sonarfleet::bridge {

map_manifest_t ToLcm(const fleet::MapDescription& d, int64_t utime) {
  map_manifest_t m{};
  m.utime = utime;
  m.map_version = d.version;
  m.resolution_m = d.geometry.resolution_m;
  m.origin = ToLcm(d.geometry.origin);
  m.width = d.geometry.width;
  m.height = d.geometry.height;
  m.encoding = map_manifest_t::ENC_ZLIB_INT8;
  m.raw_bytes = d.raw_bytes;
  m.compressed_bytes = d.compressed_bytes;
  m.chunk_bytes = d.chunk_bytes;
  std::memcpy(m.sha256, d.sha256.data(), 32);
  m.description = d.description;
  m.num_chunks = static_cast<int32_t>(d.chunk_sha256.size());
  m.chunk_sha256.resize(m.num_chunks);
  for (int32_t i = 0; i < m.num_chunks; ++i) {
    m.chunk_sha256[i].resize(32);
    std::memcpy(m.chunk_sha256[i].data(), d.chunk_sha256[i].data(), 32);
  }
  return m;
}

Result<fleet::MapDescription> FromLcm(const map_manifest_t& m) {
  using R = Result<fleet::MapDescription>;
  if (m.encoding != map_manifest_t::ENC_ZLIB_INT8) return R::Failure("unknown map encoding " + std::to_string(m.encoding));
  if (m.num_chunks < 1 || m.num_chunks > map_manifest_t::MAX_NUM_CHUNKS) return R::Failure("bad chunk count");
  if (!std::isfinite(m.resolution_m) || !std::isfinite(m.origin.x_m) || !std::isfinite(m.origin.y_m) ||
      !std::isfinite(m.origin.theta_rad))
    return R::Failure("non-finite map geometry");
  if (m.chunk_bytes <= 0 || m.chunk_bytes > map_chunk_t::MAX_NUM_BYTES) return R::Failure("bad chunk size");
  fleet::MapDescription d;
  d.version = m.map_version;
  d.geometry.resolution_m = m.resolution_m;
  d.geometry.origin = FromLcm(m.origin);
  d.geometry.width = m.width;
  d.geometry.height = m.height;
  d.raw_bytes = m.raw_bytes;
  d.compressed_bytes = m.compressed_bytes;
  d.chunk_bytes = m.chunk_bytes;
  std::memcpy(d.sha256.data(), m.sha256, 32);
  d.description = m.description;
  d.chunk_sha256.resize(m.num_chunks);
  for (int32_t i = 0; i < m.num_chunks; ++i) {
    if (m.chunk_sha256[i].size() != 32) return R::Failure("bad chunk hash");
    std::memcpy(d.chunk_sha256[i].data(), m.chunk_sha256[i].data(), 32);
  }
  return d;
}

map_chunk_t ChunkToLcm(const fleet::MapPayload& p, int32_t index, int64_t utime) {
  map_chunk_t c{};
  c.utime = utime;
  c.map_version = p.description.version;
  c.chunk_index = index;
  c.num_chunks = static_cast<int32_t>(p.chunks.size());
  c.data.assign(p.chunks[index].begin(), p.chunks[index].end());
  c.num_bytes = static_cast<int32_t>(c.data.size());
  return c;
}

}  // namespace sonarfleet::bridge
