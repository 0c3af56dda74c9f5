#pragma once
// Serves the current map version: a signed MAP_MANIFEST at a fixed rate (stateless: a
// robot that joins late or missed packets just listens), and the chunks a MAP_REQUEST
// asks for, rate-limited so one robot cannot flood the network.
#include <lcm/lcm-cpp.hpp>

#include <deque>
#include <string>

#include "core/bridge/auth.h"
#include "core/common/counters.h"
#include "core/fleet/map_payload.h"

namespace sonarfleet::server {

struct MapServiceOptions {
  double manifest_period_s = 1.0;
  int max_chunks_per_second = 200;  // 200 x 60 kB = 12 MB/s at most
  int32_t chunk_bytes = 60000;      // <= map_chunk_t::MAX_NUM_BYTES
};

class MapService {
 public:
  MapService(lcm::LCM& lcm, bridge::Signer* signer, const MapServiceOptions& options = {});
  // A new current version (>= 1, above the previous one).
  void SetMap(const grid::OccupancyGrid& map, int64_t version, const std::string& description);
  int64_t version() const { return payload_.description.version; }
  // Publishes the manifest when due and the queued chunks within the rate limit.
  void Tick(int64_t utime);
  const Counters& rejected() const { return rejected_; }
  int64_t chunks_sent() const { return chunks_sent_; }

 private:
  void OnRequest(const lcm::ReceiveBuffer* rbuf, const std::string& channel);

  lcm::LCM& lcm_;
  bridge::Signer* signer_;
  MapServiceOptions options_;
  fleet::MapPayload payload_;
  std::deque<int32_t> queue_;
  std::vector<char> queued_;
  Counters rejected_;
  int64_t next_manifest_ = 0;
  int64_t budget_utime_ = 0;
  double budget_ = 0.0;
  int64_t chunks_sent_ = 0;
};

}  // namespace sonarfleet::server
