#pragma once
// fleet-agent's side of the map download (issue 5 item 1): takes the map the fleet server
// serves (MAP_MANIFEST signed by a server key -> MAP_REQUEST for the missing chunks ->
// MAP_CHUNK, each chunk checked against the signed hashes, the whole against the signed
// SHA-256, bridge::MapReceiver), first before the agent starts, then every newer version.
// Which one the agent uses is the directive's map_version (Select): until a directive names
// one, the newest; a version the directive names that is not here yet is fetched when the
// server announces it, an older one it names is taken from the versions kept.
#include <lcm/lcm-cpp.hpp>

#include <atomic>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "core/bridge/fleet_clock.h"
#include "core/bridge/map_transfer.h"
#include "core/common/result.h"

namespace sonarfleet::agents {

struct MapClientOptions {
  bridge::MapReceiverOptions receiver;  // signer_role and requester_id are set by MapClient
  int keep_versions = 3;  // received versions kept for Select (the last ones received)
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
  // It is also kept for Select.
  std::optional<bridge::ReceivedMap> Poll();
  // The map the agent should switch to, if any: the version `directed` names (0: none named
  // yet, then the newest kept), when it is not `in_use` and has been received. Polls first.
  // A directed version older than the newest received and not kept is fetched again when
  // the server announces it.
  std::optional<bridge::ReceivedMap> Select(int64_t directed, int64_t in_use);
  // Pure choice behind Select: the version to use among `kept` (ascending), or `in_use`
  // when the wanted one is not there.
  static int64_t ChooseVersion(int64_t directed, int64_t in_use, const std::vector<int64_t>& kept);
  std::vector<int64_t> kept_versions() const;
  int64_t version() const { return receiver_.have_version(); }
  const bridge::MapReceiver& receiver() const { return receiver_; }

 private:
  void OnClock(const lcm::ReceiveBuffer* rbuf, const std::string& channel);
  void Keep(const bridge::ReceivedMap& map);

  lcm::LCM& lcm_;
  std::string robot_id_;
  bridge::SimOrWallClock clock_;
  bridge::MapReceiver receiver_;
  lcm::Subscription* clock_sub_ = nullptr;
  bool answer_ticks_ = false;
  MapClientOptions options_;
  std::map<int64_t, bridge::ReceivedMap> kept_;
  std::vector<int64_t> received_order_;  // of kept_, oldest first
  int64_t refetch_requested_ = 0;  // the older version asked for again (once per version)
};

}  // namespace sonarfleet::agents
