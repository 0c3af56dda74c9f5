#include "fleet-server/node/map_service.h"

#include <algorithm>
#include <sonarfleet/map_request_t.hpp>

#include "core/bridge/channels.h"
#include "core/bridge/decode.h"
#include "core/bridge/map_conversions.h"

namespace sonarfleet::server {

namespace ch = bridge::channels;

MapService::MapService(lcm::LCM& lcm, bridge::Signer* signer, const MapServiceOptions& options)
    : lcm_(lcm), signer_(signer), options_(options) {
  lcm_.subscribe(ch::kMapRequest, &MapService::OnRequest, this);
}

void MapService::SetMap(const grid::OccupancyGrid& map, int64_t version, const std::string& description) {
  payload_ = fleet::EncodeMap(map, version, description, options_.chunk_bytes);
  queue_.clear();
  queued_.assign(payload_.chunks.size(), 0);
  next_manifest_ = 0;  // announce the new version at once
}

void MapService::OnRequest(const lcm::ReceiveBuffer* rbuf, const std::string& channel) {
  auto r = bridge::Decode<map_request_t>(rbuf, channel);
  if (!r) {
    rejected_.Increment("malformed");
    return;
  }
  if (payload_.chunks.empty() || (r->map_version != -1 && r->map_version != version())) {
    rejected_.Increment("unknown_map_version");
    return;
  }
  auto want = [&](int32_t i) {
    if (i < 0 || i >= static_cast<int32_t>(payload_.chunks.size())) {
      rejected_.Increment("bad_chunk_index");
      return;
    }
    if (!queued_[i]) {  // asked by several robots: sent once (everyone hears it)
      queued_[i] = 1;
      queue_.push_back(i);
    }
  };
  if (r->chunk_indices.empty()) {
    for (int32_t i = 0; i < static_cast<int32_t>(payload_.chunks.size()); ++i) want(i);
  } else {
    for (int32_t i : r->chunk_indices) want(i);
  }
}

void MapService::Tick(int64_t utime) {
  if (payload_.chunks.empty() || !signer_) return;
  if (utime >= next_manifest_) {
    map_manifest_t m = bridge::ToLcm(payload_.description, utime);
    signer_->Sign(&m, utime);
    lcm_.publish(ch::kMapManifest, &m);
    next_manifest_ = utime + static_cast<int64_t>(options_.manifest_period_s * 1e6);
  }
  // Token bucket of max_chunks_per_second, at most one second's worth saved up.
  if (budget_utime_ > 0) budget_ += (utime - budget_utime_) * 1e-6 * options_.max_chunks_per_second;
  budget_utime_ = utime;
  budget_ = std::min(budget_, static_cast<double>(options_.max_chunks_per_second));
  while (!queue_.empty() && budget_ >= 1.0) {
    const int32_t i = queue_.front();
    queue_.pop_front();
    queued_[i] = 0;
    const map_chunk_t c = bridge::ChunkToLcm(payload_, i, utime);
    lcm_.publish(ch::kMapChunk, &c);
    budget_ -= 1.0;
    ++chunks_sent_;
  }
}

}  // namespace sonarfleet::server
