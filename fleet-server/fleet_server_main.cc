// fleet-server --map MAP.yaml --fleet-key KEYS.yaml [--db FLEET.db] [--url URL]
//              [--report-period S]
// The classroom's central process: takes signed tasks, assigns them to robots by path
// cost, re-dispatches around failures and publishes each robot's signed directive.
// Tasks and their history live in an SQLite database (--db), so a killed server resumes.
#include <chrono>
#include <cstdio>
#include <lcm/lcm-cpp.hpp>

#include "core/bridge/process_support.h"
#include "core/common/flags.h"
#include "core/io/fleet_key_io.h"
#include "core/io/map_io.h"
#include "fleet-server/node/fleet_server_node.h"

using namespace sonarfleet;

int main(int argc, char** argv) {
  Flags flags(argc, argv, {"help"});
  if (flags.Has("help")) {
    std::printf("usage: fleet-server --map MAP.yaml --fleet-key KEYS.yaml [--db FLEET.db] [--url URL]\n");
    return 0;
  }
  const std::string map_path = flags.String("map", "");
  const std::string key_path = flags.String("fleet-key", "");
  const std::string db_path = flags.String("db", "");
  const std::string url = flags.String("url", "");
  const double report_period_s = flags.Double("report-period", 10.0);
  if (const std::string e = flags.Errors(); !e.empty() || map_path.empty() || key_path.empty()) {
    std::fprintf(stderr, "fleet-server: %s\n", e.empty() ? "--map and --fleet-key are required" : e.c_str());
    return 2;
  }
  auto map = io::LoadRosMap(map_path);
  if (!map) {
    std::fprintf(stderr, "fleet-server: %s\n", map.error().c_str());
    return 1;
  }
  server::FleetServerOptions options;
  auto keys = io::LoadKeyring(key_path);
  if (!keys) {
    std::fprintf(stderr, "fleet-server: %s\n", keys.error().c_str());
    return 1;
  }
  if (!keys->FirstWithRole(security::KeyRole::kServer)) {
    std::fprintf(stderr, "fleet-server: %s has no key with role server to sign directives\n", key_path.c_str());
    return 1;
  }
  options.keys = std::move(*keys);
  std::unique_ptr<io::TaskStore> store;
  if (!db_path.empty()) {
    auto s = io::TaskStore::Open(db_path);
    if (!s) {
      std::fprintf(stderr, "fleet-server: %s\n", s.error().c_str());
      return 1;
    }
    store = std::move(*s);
  }
  lcm::LCM lcm(url);
  if (!lcm.good()) {
    std::fprintf(stderr, "fleet-server: cannot open LCM (url '%s')\n", url.c_str());
    return 1;
  }
  auto& stop = bridge::InstallStopSignalHandlers();
  // Directive sequence numbers start at the wall clock in us: above anything a previous
  // run of this server signed.
  server::FleetServerNode node(lcm, map->grid, store.get(), options, bridge::WallUtime());
  std::fprintf(stderr, "fleet-server: map %s, %zu tasks loaded%s\n", map_path.c_str(), node.tasks().tasks().size(),
               store ? (" from " + db_path).c_str() : " (no --db: nothing persists)");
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
      last_sim = node.sim_utime();
      next_tick += std::chrono::milliseconds(50);
    }
    if (std::chrono::steady_clock::now() >= next_report) {
      std::fprintf(stderr, "fleet-server: events %s; rejected %s\n", node.events().ToString().c_str(),
                   node.rejected().ToString().c_str());
      next_report += std::chrono::duration<double>(report_period_s);
    }
  }
  std::fprintf(stderr, "fleet-server: stopping; events %s; rejected %s\n", node.events().ToString().c_str(),
               node.rejected().ToString().c_str());
  return 0;
}
