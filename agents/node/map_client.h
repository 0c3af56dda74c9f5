#pragma once
// fleet-agent's side of the map download (issue 5 item 1): takes the map the fleet server
// serves (MAP_MANIFEST signed by a server key -> MAP_REQUEST for the missing chunks ->
// MAP_CHUNK, each chunk checked against the signed hashes, the whole against the signed
// SHA-256, bridge::MapReceiver), first before the agent starts, then every newer version.
#include <lcm/lcm-cpp.hpp>

#include <atomic>
#include <optional>
#include <string>

#include "core/bridge/fleet_clock.h"
#include "core/bridge/map_transfer.h"
#include "core/common/result.h"

namespace sonarfleet::agents {

struct MapClientOptions {
  bridge::MapReceiverOptions receiver;  // signer_role and requester_id are set by MapClient
};

class MapClient {
 public:
  // `keys` must hold the server's key.
  MapClient(lcm::LCM& lcm, const std::string& robot_id, security::Keyring keys, const MapClientOptions& options = {});
  ~MapClient();
  MapClient(const MapClient&) = delete;
  MapClient& operator=(const MapClient&) = delete;

  // Blocks until the served map is complete and verified. Meanwhile it answers every
  // SIM_CLOCK tick with a standstill on DRIVE_<robot_id>, so a lockstep simulator (and a
  // server that ticks on sim time) keeps running while this robot has no map yet. Fails
  // after timeout_s of wall time (saying what went wrong last) or when `stop` is set.
  Result<bridge::ReceivedMap> FetchFirst(double timeout_s, const std::atomic<bool>* stop = nullptr);
  // A newer version, when one completed (call from the agent's loop; handles no LCM itself).
  std::optional<bridge::ReceivedMap> Poll();
  int64_t version() const { return receiver_.have_version(); }
  const bridge::MapReceiver& receiver() const { return receiver_; }

 private:
  void OnClock(const lcm::ReceiveBuffer* rbuf, const std::string& channel);

  lcm::LCM& lcm_;
  std::string robot_id_;
  bridge::SimOrWallClock clock_;
  bridge::MapReceiver receiver_;
  lcm::Subscription* clock_sub_ = nullptr;
  bool answer_ticks_ = false;
};

}  // namespace sonarfleet::agents
