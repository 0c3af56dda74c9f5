#pragma once
// map_manifest_t / map_chunk_t <-> core/fleet/map_payload.h.
#include <sonarfleet/map_chunk_t.hpp>
#include <sonarfleet/map_manifest_t.hpp>

#include <vector>

#include "core/common/result.h"
#include "core/fleet/map_payload.h"

namespace sonarfleet::bridge {

// Unsigned (auth zero): sign it before publishing.
map_manifest_t ToLcm(const fleet::MapDescription& d, int64_t utime);
// Checks the encoding, counts and finiteness; MapAssembler::Start checks the rest.
Result<fleet::MapDescription> FromLcm(const map_manifest_t& m);

map_chunk_t ChunkToLcm(const fleet::MapPayload& p, int32_t index, int64_t utime);

}  // namespace sonarfleet::bridge
