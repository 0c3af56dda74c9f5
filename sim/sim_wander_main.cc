// sim-wander --robot ID [--world FILE|NAME] [--seed S] [--url URL] [--robots-dir DIR] [--still]
// Wanders one simulated robot on its sonars (its nominal robot model comes from the world).
// --still answers every lockstep tick with a standstill instead: the body of a robot whose
// agent died (the simulator waits for every robot's DRIVE).
#include <cstdio>
#include <lcm/lcm-cpp.hpp>

#include "core/bridge/process_support.h"
#include "core/common/flags.h"
#include "sim/engine/world.h"
#include "sim/node/wander_node.h"

using namespace sonarfleet;

int main(int argc, char** argv) {
  Flags flags(argc, argv, {"help", "still"});
  if (flags.Has("help")) {
    std::printf("usage: sim-wander --robot ID [--world FILE|NAME] [--seed S] [--url URL] [--robots-dir DIR] [--still]\n");
    return 0;
  }
  const std::string robot_id = flags.String("robot", "");
  const std::string world_arg = flags.String("world", "classroom");
  const uint64_t seed = static_cast<uint64_t>(flags.Int("seed", 1));
  const std::string url = flags.String("url", "");
  const std::string robots_dir = flags.String("robots-dir", sim::DefaultRobotsDir());
  const bool still = flags.Bool("still");
  if (const std::string e = flags.Errors(); !e.empty() || robot_id.empty()) {
    std::fprintf(stderr, "sim-wander: %s\n", e.empty() ? "--robot is required" : e.c_str());
    return 2;
  }
  auto world = sim::LoadWorld(sim::ResolveWorldPath(world_arg), {robots_dir});
  if (!world) {
    std::fprintf(stderr, "sim-wander: %s\n", world.error().c_str());
    return 1;
  }
  const sim::WorldRobot* robot = nullptr;
  for (const auto& r : world->robots)
    if (r.id == robot_id) robot = &r;
  if (robot == nullptr) {
    std::fprintf(stderr, "sim-wander: world '%s' has no robot '%s'\n", world->name.c_str(), robot_id.c_str());
    return 2;
  }
  lcm::LCM lcm(url);
  if (!lcm.good()) {
    std::fprintf(stderr, "sim-wander: cannot open LCM (url '%s')\n", url.c_str());
    return 1;
  }
  auto& stop = bridge::InstallStopSignalHandlers();
  // Each robot wanders differently but reproducibly.
  uint64_t robot_seed = seed * 1000003ULL;
  for (char c : robot_id) robot_seed = (robot_seed ^ static_cast<unsigned char>(c)) * 1099511628211ULL;  // FNV-1a
  control::WanderOptions wander;
  if (still) wander.cruise_v_mps = wander.turn_omega_radps = wander.wander_omega_radps = 0.0;
  sim::WanderNode node(lcm, robot_id, control::Wander(wander, robot->nominal.sonar.mounts, robot_seed));
  bridge::HeartbeatPublisher heartbeat(lcm, "sim-wander", robot_id);
  while (!stop.load()) {
    lcm.handleTimeout(100);
    heartbeat.MaybePublish(bridge::WallUtime());
  }
  std::fprintf(stderr, "sim-wander %s: %lld commands, rejected inputs: %s\n", robot_id.c_str(),
               static_cast<long long>(node.commands_sent()), node.rejected().ToString().c_str());
  return 0;
}
