// fleet-server [--map MAP.yaml] --fleet-key KEYS.yaml [--db FLEET.db] [--url URL]
//              [--report-period S] [--near-robot-speed V] [--near-robot-m D]
// The classroom's central process: takes signed tasks, assigns them to robots by path
// cost, re-dispatches around failures and publishes each robot's signed directive. It
// serves the shared map (MAP_MANIFEST / MAP_CHUNK) and takes new versions uploaded by the
// calibration rig (signed by a rig key of KEYS.yaml), and serves robots' calibrations.
// Tasks, map versions and calibrations live in an SQLite database (--db), so a killed
// server resumes; it serves the newest stored map, --map being only the first version of
// a new database. Without --map and without a stored map it waits for the first upload.
#include <chrono>
#include <cstdio>
#include <lcm/lcm-cpp.hpp>

#include <optional>

#include "core/bridge/channels.h"
#include "core/bridge/fleet_clock.h"
#include "core/bridge/process_support.h"
#include "core/common/flags.h"
#include "core/io/fleet_key_io.h"
#include "core/io/map_io.h"
#include "core/io/map_store.h"
#include "fleet-server/node/fleet_server_node.h"
#include "fleet-server/node/map_service.h"

using namespace sonarfleet;

namespace {

// Without a map to start from: takes uploads only (nothing served) until the first one is
// accepted and stored. False when stopped first.
bool WaitForFirstUpload(lcm::LCM& lcm, const security::FleetKey& server_key,
                        const server::MapServiceOptions& options, const std::atomic<bool>& stop) {
  bridge::SimOrWallClock clock;
  lcm::Subscription* sub = lcm.subscribe(bridge::channels::kSimClock, &bridge::SimOrWallClock::OnClock, &clock);
  bridge::Signer signer(server_key, bridge::WallUtime());
  server::MapService service(lcm, &signer, options);
  std::fprintf(stderr, "fleet-server: no map yet: waiting for the calibration rig's upload (MAP_UPLOAD_MANIFEST)\n");
  while (!stop.load() && service.version() == 0) {
    lcm.handleTimeout(50);
    service.Tick(clock.Now());
  }
  lcm.unsubscribe(sub);
  return service.version() > 0;
}

}  // namespace

int main(int argc, char** argv) {
  Flags flags(argc, argv, {"help"});
  if (flags.Has("help")) {
    std::printf("usage: fleet-server [--map MAP.yaml] --fleet-key KEYS.yaml [--db FLEET.db] [--url URL]\n"
                "                    [--report-period S] [--near-robot-speed V] [--near-robot-m D]\n"
                "  --near-robot-speed V: directives cap a robot at V m/s while another localized robot is\n"
                "    within --near-robot-m D (centre to centre) ahead of it (defaults %.2f m/s, %.1f m; 0: off)\n",
                server::FleetServerOptions().proximity_speed.max_v_mps,
                server::FleetServerOptions().proximity_speed.near_m);
    return 0;
  }
  const std::string map_path = flags.String("map", "");
  const std::string key_path = flags.String("fleet-key", "");
  const std::string db_path = flags.String("db", "");
  const std::string url = flags.String("url", "");
  const double report_period_s = flags.Double("report-period", 10.0);
  server::FleetServerOptions options;
  options.proximity_speed.max_v_mps = flags.Double("near-robot-speed", options.proximity_speed.max_v_mps);
  options.proximity_speed.near_m = flags.Double("near-robot-m", options.proximity_speed.near_m);
  if (const std::string e = flags.Errors(); !e.empty() || key_path.empty()) {
    std::fprintf(stderr, "fleet-server: %s\n", e.empty() ? "--fleet-key is required" : e.c_str());
    return 2;
  }
  if (map_path.empty() && db_path.empty()) {
    std::fprintf(stderr, "fleet-server: without --map, --db is required (uploaded maps are stored there)\n");
    return 2;
  }
  std::optional<io::RosMap> map_file;
  if (!map_path.empty()) {
    auto map = io::LoadRosMap(map_path);
    if (!map) {
      std::fprintf(stderr, "fleet-server: %s\n", map.error().c_str());
      return 1;
    }
    map_file = std::move(*map);
  }
  auto keys = io::LoadKeyring(key_path);
  if (!keys) {
    std::fprintf(stderr, "fleet-server: %s\n", keys.error().c_str());
    return 1;
  }
  const security::FleetKey* server_key = keys->FirstWithRole(security::KeyRole::kServer);
  if (!server_key) {
    std::fprintf(stderr, "fleet-server: %s has no key with role server to sign directives\n", key_path.c_str());
    return 1;
  }
  if (!keys->FirstWithRole(security::KeyRole::kRig))
    std::fprintf(stderr, "fleet-server: %s has no key with role rig: map and calibration uploads will be refused\n",
                 key_path.c_str());
  options.keys = *keys;
  options.map_service.upload_keys = *keys;
  options.map_description = "the server's --map " + map_path;
  std::unique_ptr<io::TaskStore> store;
  std::unique_ptr<io::MapStore> map_store;
  if (!db_path.empty()) {
    auto s = io::TaskStore::Open(db_path);
    if (!s) {
      std::fprintf(stderr, "fleet-server: %s\n", s.error().c_str());
      return 1;
    }
    store = std::move(*s);
    auto m = io::MapStore::Open(db_path);
    if (!m) {
      std::fprintf(stderr, "fleet-server: %s\n", m.error().c_str());
      return 1;
    }
    map_store = std::move(*m);
    options.map_service.store = map_store.get();
  }
  lcm::LCM lcm(url);
  if (!lcm.good()) {
    std::fprintf(stderr, "fleet-server: cannot open LCM (url '%s')\n", url.c_str());
    return 1;
  }
  auto& stop = bridge::InstallStopSignalHandlers();
  // The map the node starts with (its costmap plans on it): the newest stored version,
  // else --map (stored as version 1), else the first upload.
  std::optional<io::StoredMap> stored;
  auto newest_stored = [&]() -> bool {
    if (!map_store) return true;
    auto n = map_store->Newest();
    if (!n) {
      std::fprintf(stderr, "fleet-server: %s\n", n.error().c_str());
      return false;
    }
    stored = std::move(*n);
    return true;
  };
  if (!newest_stored()) return 1;
  if (!stored && !map_file) {
    if (!WaitForFirstUpload(lcm, *server_key, options.map_service, stop)) return 0;
    if (!newest_stored() || !stored) return 1;
  }
  grid::OccupancyGrid start_map = map_file ? map_file->grid : grid::OccupancyGrid(grid::GridGeometry{});
  if (stored) {
    auto g = fleet::DecodePayload(stored->description, stored->payload);
    if (!g) {
      std::fprintf(stderr, "fleet-server: %s: stored map version %lld: %s\n", db_path.c_str(),
                   static_cast<long long>(stored->description.version), g.error().c_str());
      return 1;
    }
    start_map = std::move(*g);
  }
  // Directive sequence numbers start at the wall clock in us: above anything a previous
  // run of this server signed.
  server::FleetServerNode node(lcm, start_map, store.get(), options, bridge::WallUtime());
  std::fprintf(stderr, "fleet-server: map version %lld (%s), %zu tasks loaded%s\n",
               static_cast<long long>(node.map_service().version()),
               stored ? ("stored in " + db_path).c_str() : map_path.c_str(), node.tasks().tasks().size(),
               store ? (" from " + db_path).c_str() : " (no --db: nothing persists)");
  bridge::Signer calibration_signer(*server_key, bridge::WallUtime());
  server::CalibrationServiceOptions calibration_options;
  calibration_options.upload_keys = *keys;
  calibration_options.store = map_store.get();
  server::CalibrationService calibrations(lcm, &calibration_signer, calibration_options);
  bridge::HeartbeatPublisher heartbeat(lcm, "fleet-server");
  // A simulator announces itself with SIM_CLOCK within a second (it repeats the clock every
  // 0.2 s while it waits); only without one does the server tick on the wall clock. Ticking
  // at once would stamp the tasks a restarted server finishes under a simulator with wall time.
  auto next_tick = std::chrono::steady_clock::now() + std::chrono::seconds(1);
  auto next_report = next_tick + std::chrono::duration<double>(report_period_s);
  int64_t last_sim = -1;
  while (!stop.load()) {
    lcm.handleTimeout(10);
    const int64_t now = node.follows_sim_clock() ? node.sim_utime() : bridge::WallUtime();
    heartbeat.MaybePublish(now);
    // 20 Hz on the wall clock; under the simulator on every new sim time.
    const bool due = node.follows_sim_clock() ? node.sim_utime() != last_sim
                                              : std::chrono::steady_clock::now() >= next_tick;
    if (due) {
      node.Tick(now);
      calibrations.Tick(now);
      last_sim = node.sim_utime();
      next_tick += std::chrono::milliseconds(50);
    }
    if (std::chrono::steady_clock::now() >= next_report) {
      std::fprintf(stderr, "fleet-server: events %s; rejected %s; map version %lld, rejected %s; calibrations %zu, rejected %s\n",
                   node.events().ToString().c_str(), node.rejected().ToString().c_str(),
                   static_cast<long long>(node.map_service().version()),
                   node.map_service().rejected().ToString().c_str(), calibrations.size(),
                   calibrations.rejected().ToString().c_str());
      next_report += std::chrono::duration<double>(report_period_s);
    }
  }
  std::fprintf(stderr, "fleet-server: stopping; events %s; rejected %s\n", node.events().ToString().c_str(),
               node.rejected().ToString().c_str());
  return 0;
}
