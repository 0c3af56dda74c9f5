// fleet-sim --world FILE|NAME [--seed S] [--lockstep] [--speed X] [--robots N]
//           [--duration S] [--url URL] [--robots-dir DIR] [--quiet] [--summary FILE]
//           [--true-like WORLD:ROBOT]
#include <algorithm>
#include <cstdio>
#include <lcm/lcm-cpp.hpp>

#include "core/bridge/process_support.h"
#include "core/common/flags.h"
#include "sim/engine/world.h"
#include "sim/node/fleet_sim_node.h"

using namespace sonarfleet;

int main(int argc, char** argv) {
  Flags flags(argc, argv, {"lockstep", "quiet", "help", "list-robots"});
  if (flags.Has("help")) {
    std::printf(
        "usage: fleet-sim --world FILE|NAME [--seed S] [--lockstep] [--speed X] [--robots N]\n"
        "                 [--duration S] [--url URL] [--robots-dir DIR] [--quiet] [--list-robots]\n"
        "                 [--summary FILE] [--true-like WORLD:ROBOT]\n"
        "Simulates the world's robots and publishes their sensors over LCM (channels: lcmtypes/README.md).\n"
        "--speed X: X times real time (default 1); with --lockstep a cap (default: none).\n"
        "--true-like WORLD:ROBOT: every robot's TRUE wheels and sonar mounts are off its nominal model as\n"
        "  ROBOT's are in WORLD (e.g. calibration-eval:ref, the rig's calibration run), instead of its own.\n");
    return 0;
  }
  const std::string world_arg = flags.String("world", "classroom");
  const uint64_t seed = static_cast<uint64_t>(flags.Int("seed", 1));
  sim::FleetSimNodeOptions node_options;
  node_options.lockstep = flags.Bool("lockstep");
  node_options.speed = flags.Double("speed", 1.0);  // real time: the pace; lockstep: a cap
  node_options.duration_s = flags.Double("duration", 0.0);
  node_options.quiet = flags.Bool("quiet");
  const long long num_robots = flags.Int("robots", 0);
  const std::string url = flags.String("url", "");
  const bool list_robots = flags.Bool("list-robots");
  const std::string summary_path = flags.String("summary", "");
  const std::string robots_dir = flags.String("robots-dir", sim::DefaultRobotsDir());
  const std::string true_like = flags.String("true-like", "");
  if (const std::string e = flags.Errors(); !e.empty()) {
    std::fprintf(stderr, "fleet-sim: %s (see --help)\n", e.c_str());
    return 2;
  }
  // Lockstep runs as fast as its clients answer unless --speed caps it.
  if (node_options.lockstep && !flags.Has("speed")) node_options.speed = 0.0;
  auto world = sim::LoadWorld(sim::ResolveWorldPath(world_arg), {robots_dir});
  if (!world) {
    std::fprintf(stderr, "fleet-sim: %s\n", world.error().c_str());
    return 1;
  }
  if (num_robots < 0 || num_robots > static_cast<long long>(world->robots.size())) {
    std::fprintf(stderr, "fleet-sim: --robots %lld: world '%s' has %zu robots\n", num_robots, world->name.c_str(),
                 world->robots.size());
    return 2;
  }
  if (num_robots > 0) world->robots.resize(static_cast<size_t>(num_robots));
  if (!true_like.empty()) {
    const size_t colon = true_like.find(':');
    if (colon == std::string::npos || colon == 0 || colon + 1 == true_like.size()) {
      std::fprintf(stderr, "fleet-sim: --true-like: expected WORLD:ROBOT, got '%s'\n", true_like.c_str());
      return 2;
    }
    const std::string like_world = true_like.substr(0, colon), like_id = true_like.substr(colon + 1);
    auto other = sim::LoadWorld(sim::ResolveWorldPath(like_world), {robots_dir});
    if (!other) {
      std::fprintf(stderr, "fleet-sim: --true-like: %s\n", other.error().c_str());
      return 1;
    }
    const auto it = std::find_if(other->robots.begin(), other->robots.end(),
                                 [&](const sim::WorldRobot& r) { return r.id == like_id; });
    if (it == other->robots.end()) {
      std::fprintf(stderr, "fleet-sim: --true-like: world '%s' has no robot '%s'\n", like_world.c_str(), like_id.c_str());
      return 2;
    }
    if (auto s = sim::GiveTrueParametersOf(*it, &*world); !s) {
      std::fprintf(stderr, "fleet-sim: --true-like: %s\n", s.error().c_str());
      return 1;
    }
  }
  if (list_robots) {
    for (const auto& r : world->robots) std::printf("%s\n", r.id.c_str());
    return 0;
  }

  sim::FleetSimulatorOptions sim_options;
  sim_options.seed = seed;
  // Lockstep runs are reproducible, so their clock starts at a fixed time too.
  sim_options.start_utime = node_options.lockstep ? 1'000'000 : bridge::WallUtime();
  sim::FleetSimulator simulator(std::move(*world), sim_options);

  lcm::LCM lcm(url);
  if (!lcm.good()) {
    std::fprintf(stderr, "fleet-sim: cannot open LCM (url '%s')\n", url.c_str());
    return 1;
  }
  auto& stop = bridge::InstallStopSignalHandlers();
  sim::FleetSimNode node(lcm, simulator, node_options);
  if (!node_options.quiet)
    std::fprintf(stderr, "fleet-sim: world '%s', %d robots, %s\n", simulator.world().name.c_str(),
                 simulator.num_robots(), node_options.lockstep ? "lockstep" : "real time");
  const int rc = node.Run(stop);
  if (!summary_path.empty()) {
    // The run's outcome from the simulator itself (no packet can be lost here): one
    // line per robot, used by tests and printed by the demo.
    std::FILE* f = std::fopen(summary_path.c_str(), "w");
    if (f == nullptr) {
      std::fprintf(stderr, "fleet-sim: %s: cannot write summary\n", summary_path.c_str());
      return 1;
    }
    std::fprintf(f, "# robot x_m y_m theta_rad distance_m collisions (sim time %.3f s, seed %llu)\n",
                 simulator.utime() * 1e-6, static_cast<unsigned long long>(seed));
    for (int i = 0; i < simulator.num_robots(); ++i) {
      const auto& s = simulator.state(i);
      std::fprintf(f, "%s %.6f %.6f %.6f %.3f %d\n", simulator.world().robots[i].id.c_str(), s.pose.x, s.pose.y,
                   s.pose.theta, s.distance_travelled_m, s.num_collisions);
    }
    std::fclose(f);
  }
  return rc;
}
