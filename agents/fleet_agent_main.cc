// fleet-agent --robot ID [--map MAP.yaml|server] [--model NAME] [--seed S] [--url URL]
//             [--patrol "x,y;x,y;..."] [--patrol-random N] [--robots-dir DIR]
//             [--fleet-key KEYS.yaml] [--allow-unsigned] [--calibration CAL.yaml]
// fleet-agent --replay LOG --robot ID --map MAP.yaml --trajectory OUT [--model NAME] [--seed S]
// Localizes the robot globally on its sonars (no initial guess), then drives it to the
// goals of its directive (DIRECTIVE_<id>) or, without one, around its patrol list.
// Without --map (or with --map server) it takes the map the fleet server serves, verified
// with the server key of --fleet-key, and every newer version later without resetting
// its localization; the version it uses is the one the directive names (until one does, the
// newest). The robot's calibration comes from CALIBRATION_<id> (signed by the server) or
// --calibration CAL.yaml (offline), checked against the nominal model (agents/node/agent_calibration.h).
#include <chrono>
#include <cstdio>
#include <future>
#include <optional>
#include <lcm/lcm-cpp.hpp>
#include <random>
#include <set>
#include <sstream>
#include <thread>

#include "agents/node/fleet_agent_node.h"
#include "agents/node/map_client.h"
#include "agents/node/replay.h"
#include "core/bridge/process_support.h"
#include "core/common/flags.h"
#include "core/common/robot_id.h"
#include "core/io/fleet_key_io.h"
#include "core/io/map_io.h"
#include "core/io/robot_model_io.h"

#ifndef SONARFLEET_SOURCE_DIR
#define SONARFLEET_SOURCE_DIR "."
#endif

using namespace sonarfleet;

namespace {

bool ParsePatrol(const std::string& text, std::vector<navigation::Goal>* goals) {
  std::stringstream in(text);
  for (std::string item; std::getline(in, item, ';');) {
    double x, y;
    char comma;
    std::stringstream p(item);
    if (!(p >> x >> comma >> y) || comma != ',') return false;
    navigation::Goal g;
    g.id = "patrol-" + std::to_string(goals->size());
    g.pose = {x, y, 0.0};
    g.xy_tolerance_m = 0.25;
    goals->push_back(g);
  }
  return !goals->empty();
}

}  // namespace

int main(int argc, char** argv) {
  Flags flags(argc, argv, {"help", "allow-unsigned", "no-calibration", "evidence-scatter-only", "no-rival-audit",
                             "no-peers", "no-peer-avoidance", "require-calibration"});
  if (flags.Has("help")) {
    std::printf("usage: fleet-agent --robot ID [--map MAP.yaml|server] [--model NAME] [--seed S] [--url URL]\n"
                "                   [--patrol \"x,y;x,y\"] [--patrol-random N] [--robots-dir DIR]\n"
                "                   [--fleet-key KEYS.yaml] [--allow-unsigned] [--calibration CAL.yaml]\n"
                "                   [--no-calibration]\n"
                "  Directives (DIRECTIVE_<id>) are obeyed only when signed by a server key of KEYS.yaml;\n"
                "  --allow-unsigned also obeys unsigned ones (a bench without a fleet server).\n"
                "  Without --map (or --map server) the map is the fleet server's (needs --fleet-key); newer\n"
                "  version used is the one the server's directive names (the newest until one does).\n"
                "  --map-timeout-s S: how long to wait for it (default 120).\n"
                "  --calibration CAL.yaml: this robot's calibration (else the one served on CALIBRATION_<id>).\n"
                "  --no-calibration: ignore CALIBRATION_<id> (nominal parameters; to measure the difference).\n"
                "  --require-calibration: take no task (report ERROR_NO_CALIBRATION) until a calibration of\n"
                "    this robot is applied (served, or --calibration).\n"
                "  --lost-evidence E: go lost when the readings' evidence against the estimate sums to E\n"
                "    (MclOptions::lost_evidence; default %.0f, negative: off); --evidence-scatter-only:\n"
                "    a localized robot then only gets uniform particles (MclOptions::evidence_scatter_only).\n"
                "  --no-rival-audit: localized without checking the map for a look-alike place\n"
                "    (SonarLocalizerOptions::audit; to measure the difference).\n"
                "  --evidence-shorter E: what an echo far short of the map counts against the estimate\n"
                "    (MclOptions::evidence_shorter, default %.1f; 0: nothing).\n"
                "  --no-peers: do not hear the other robots' STATUS_<id> (their places then do not explain\n"
                "    echoes off them; FleetAgentOptions::hear_peers, to measure the difference).\n"
                "  --no-peer-avoidance: hear them, but the avoidance keeps clear only of what the sonars\n"
                "    hear of them (FleetAgentOptions::avoid_peers).\n"
                "       fleet-agent --replay LOG --robot ID --map MAP.yaml --trajectory OUT [--model NAME] [--seed S]\n",
                agents::FleetAgentOptions().localizer.mcl.lost_evidence,
                agents::FleetAgentOptions().localizer.mcl.evidence_shorter);
    return 0;
  }
  agents::FleetAgentOptions options;
  options.robot_id = flags.String("robot", "");
  const std::string map_path = flags.String("map", "server");
  const bool map_from_server = map_path == "server";
  const double map_timeout_s = flags.Double("map-timeout-s", 120.0);
  const std::string model_name = flags.String("model", "default");
  options.seed = static_cast<uint64_t>(flags.Int("seed", 1));
  const std::string url = flags.String("url", "");
  const std::string patrol = flags.String("patrol", "");
  const long long patrol_random = flags.Int("patrol-random", 0);
  const std::string replay = flags.String("replay", "");
  const std::string trajectory = flags.String("trajectory", "");
  const std::string robots_dir = flags.String("robots-dir", std::string(SONARFLEET_SOURCE_DIR) + "/config/robots");
  const std::string key_file = flags.String("fleet-key", "");
  const std::string calibration_path = flags.String("calibration", "");
  options.allow_unsigned_directives = flags.Bool("allow-unsigned");
  options.apply_served_calibration = !flags.Bool("no-calibration");
  options.require_calibration = flags.Bool("require-calibration");
  options.localizer.mcl.lost_evidence = flags.Double("lost-evidence", options.localizer.mcl.lost_evidence);
  options.localizer.mcl.evidence_scatter_only = flags.Bool("evidence-scatter-only");
  options.localizer.audit = !flags.Bool("no-rival-audit");
  options.localizer.mcl.evidence_shorter = flags.Double("evidence-shorter", options.localizer.mcl.evidence_shorter);
  options.hear_peers = !flags.Bool("no-peers");
  options.avoid_peers = !flags.Bool("no-peer-avoidance");
  if (const std::string e = flags.Errors(); !e.empty()) {
    std::fprintf(stderr, "fleet-agent: %s\n", e.c_str());
    return 2;
  }
  if (!key_file.empty()) {
    auto keys = io::LoadKeyring(key_file);
    if (!keys) {
      std::fprintf(stderr, "fleet-agent: %s\n", keys.error().c_str());
      return 1;
    }
    options.fleet_keys = std::move(*keys);
  }
  if (!(options.localizer.mcl.evidence_shorter >= 0.0 && options.localizer.mcl.evidence_shorter <= 10.0)) {
    std::fprintf(stderr, "fleet-agent: --evidence-shorter must be within 0..10\n");
    return 2;
  }
  if (!IsValidRobotId(options.robot_id)) {
    std::fprintf(stderr, "fleet-agent: --robot ID ([A-Za-z0-9-]{1,32}) is required\n");
    return 2;
  }
  if (map_from_server && (!replay.empty() || options.fleet_keys.FirstWithRole(security::KeyRole::kServer) == nullptr)) {
    std::fprintf(stderr, "fleet-agent: %s\n",
                 replay.empty() ? "the server's map (no --map, or --map server) needs --fleet-key with the server key"
                                : "--replay needs --map MAP.yaml");
    return 2;
  }
  if (!patrol.empty() && !ParsePatrol(patrol, &options.patrol)) {
    std::fprintf(stderr, "fleet-agent: --patrol: expected \"x,y;x,y;...\", got '%s'\n", patrol.c_str());
    return 2;
  }
  auto model = io::LoadRobotModel(robots_dir + "/" + model_name + ".yaml");
  if (!model) {
    std::fprintf(stderr, "fleet-agent: %s\n", model.error().c_str());
    return 1;
  }
  // LCM first, the server's map comes over it (a replay opens none).
  std::unique_ptr<lcm::LCM> lcm_owner;
  if (replay.empty()) {
    lcm_owner = std::make_unique<lcm::LCM>(url);
    if (!lcm_owner->good()) {
      std::fprintf(stderr, "fleet-agent: cannot open LCM (url '%s')\n", url.c_str());
      return 1;
    }
  }
  auto& stop = bridge::InstallStopSignalHandlers();
  std::unique_ptr<agents::MapClient> map_client;
  std::optional<grid::OccupancyGrid> map_grid;
  if (map_from_server) {
    map_client = std::make_unique<agents::MapClient>(*lcm_owner, options.robot_id, options.fleet_keys);
    auto got = map_client->FetchFirst(map_timeout_s, &stop);
    if (!got) {
      std::fprintf(stderr, "fleet-agent %s: %s\n", options.robot_id.c_str(), got.error().c_str());
      return stop.load() ? 0 : 1;
    }
    options.map_version = got->payload.description.version;
    options.maps_from_server = true;
    map_grid = std::move(got->grid);
  } else {
    auto map = io::LoadRosMap(map_path);
    if (!map) {
      std::fprintf(stderr, "fleet-agent: %s\n", map.error().c_str());
      return 1;
    }
    map_grid = std::move(map->grid);
  }
  const std::string map_name =
      map_from_server ? "version " + std::to_string(options.map_version) + " from the fleet server" : map_path;
  const auto t0 = std::chrono::steady_clock::now();
  auto table = std::make_shared<const localization::SonarRangeTable>(*map_grid, model->sonar.model);
  if (table->robot_cells().empty()) {
    std::fprintf(stderr, "fleet-agent %s: map %s has no free space where the robot fits\n", options.robot_id.c_str(),
                 map_name.c_str());
    return 1;
  }
  std::fprintf(stderr, "fleet-agent %s: map %s, sonar tables %.1f MB in %.1f s\n", options.robot_id.c_str(),
               map_name.c_str(), table->memory_bytes() / 1e6,
               std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  if (!replay.empty()) {
    if (!calibration_path.empty()) {
      // The replay takes the calibrated sonar mounts (its odometry is the log's, nominal).
      auto c = io::LoadCalibration(calibration_path);
      if (!c) {
        std::fprintf(stderr, "fleet-agent: %s\n", c.error().c_str());
        return 1;
      }
      const agents::CalibrationCheck check = agents::CheckCalibration(*model, options.robot_id, *c, options.calibration_limits);
      if (!check.ok) {
        std::fprintf(stderr, "fleet-agent: %s: %s\n", calibration_path.c_str(), check.detail.c_str());
        return 1;
      }
      *model = check.model;
    }
    if (trajectory.empty()) {
      std::fprintf(stderr, "fleet-agent: --replay needs --trajectory OUT\n");
      return 2;
    }
    auto stats = agents::ReplayLocalization(replay, options.robot_id, table, *model, options.localizer,
                                            options.seed, trajectory);
    if (!stats) {
      std::fprintf(stderr, "fleet-agent: %s\n", stats.error().c_str());
      return 1;
    }
    std::fprintf(stderr, "fleet-agent --replay: %lld events, %lld updates, %lld localized, rejected: %s; wrote %s\n",
                 static_cast<long long>(stats->events), static_cast<long long>(stats->updates),
                 static_cast<long long>(stats->localized_updates), stats->rejected.ToString().c_str(),
                 trajectory.c_str());
    return 0;
  }
  if (patrol_random > 0) {
    // Random goals where the robot fits, at least 2 m apart, from the seed.
    std::mt19937_64 rng(options.seed * 31 + std::hash<std::string>{}(options.robot_id) % 1000);
    const auto& cells = table->robot_cells();
    const auto& g = table->geometry();
    std::uniform_int_distribution<size_t> pick(0, cells.size() - 1);
    for (int attempt = 0; attempt < 1000 && static_cast<long long>(options.patrol.size()) < patrol_random; ++attempt) {
      const int c = cells[pick(rng)];
      const Eigen::Vector2d p = g.CellCenter(c % g.width, c / g.width);
      if (!options.patrol.empty() && (options.patrol.back().pose.translation() - p).norm() < 2.0) continue;
      navigation::Goal goal;
      goal.id = "patrol-" + std::to_string(options.patrol.size());
      goal.pose = {p.x(), p.y(), 0.0};
      goal.xy_tolerance_m = 0.25;
      options.patrol.push_back(goal);
    }
  }
  lcm::LCM& lcm = *lcm_owner;
  agents::FleetAgentNode node(lcm, *model, *map_grid, table, options);
  if (!calibration_path.empty() && !node.ApplyCalibrationFile(calibration_path)) return 1;
  bridge::HeartbeatPublisher heartbeat(lcm, "fleet-agent", options.robot_id);
  // A simulator announces itself with SIM_CLOCK; without one for a second this is a real
  // robot and the agent ticks on the wall clock.
  const auto start = std::chrono::steady_clock::now();
  auto next_tick = start + std::chrono::seconds(1);
  struct PendingMap {
    bridge::ReceivedMap map;
    std::future<std::shared_ptr<const localization::SonarRangeTable>> table;
  };
  std::optional<PendingMap> pending_map;
  std::set<int64_t> refused_versions;
  while (!stop.load()) {
    lcm.handleTimeout(10);
    heartbeat.MaybePublish(bridge::WallUtime());
    if (map_client) {
      // A new version: its tables are built on a worker thread (seconds for a big map) while
      // the agent goes on localizing, driving and answering a lockstep simulator on the old
      // one; then it is taken and the localizer keeps its particles.
      if (!pending_map) {
        auto newer = map_client->Select(node.directed_map_version(), node.map_version());
        if (newer && refused_versions.count(newer->payload.description.version)) newer.reset();
        if (newer) {
          pending_map.emplace();
          pending_map->map = std::move(*newer);
          pending_map->table = std::async(std::launch::async, [grid = pending_map->map.grid, sonar = model->sonar.model] {
            return std::make_shared<const localization::SonarRangeTable>(grid, sonar);
          });
        }
      }
      if (pending_map && pending_map->table.wait_for(std::chrono::seconds(0)) == std::future_status::ready) {
        auto new_table = pending_map->table.get();
        const long long version = static_cast<long long>(pending_map->map.payload.description.version);
        if (new_table->robot_cells().empty()) {
          std::fprintf(stderr, "fleet-agent %s: map version %lld refused: no free space where the robot fits\n",
                       options.robot_id.c_str(), version);
          refused_versions.insert(version);
        } else {
          node.SetMap(pending_map->map.grid, new_table, version);
          std::fprintf(stderr, "fleet-agent %s: map version %lld taken (localization %s kept), %s\n",
                       options.robot_id.c_str(), version, localization::MclStateName(node.estimate().state),
                       node.directed_map_version() > 0 ? "the version the directive names" : "the newest (no directive names one)");
        }
        pending_map.reset();
      }
    }
    // Without a simulator clock (a real robot) the agent ticks on the wall clock.
    if (!node.follows_sim_clock() && std::chrono::steady_clock::now() >= next_tick) {
      node.Tick(bridge::WallUtime());
      next_tick += std::chrono::microseconds(static_cast<int64_t>(options.control_period_s * 1e6));
    }
  }
  std::fprintf(stderr, "fleet-agent %s: %d goals reached, final state %s / %s, rejected inputs: %s\n",
               options.robot_id.c_str(), node.goals_reached(), localization::MclStateName(node.estimate().state),
               navigation::NavStateName(node.nav_state()), node.rejected().ToString().c_str());
  return 0;
}
