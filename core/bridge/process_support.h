#pragma once
// What every sonarfleet process needs around its node: a clean stop on SIGINT/SIGTERM,
// a 1 Hz heartbeat, and an optional application-layer message drop for fault tests.
#include <lcm/lcm-cpp.hpp>

#include <atomic>
#include <chrono>
#include <cstdint>
#include <string>

#include "core/common/result.h"

namespace sonarfleet::bridge {

// Installs SIGINT/SIGTERM handlers that set the returned flag.
std::atomic<bool>& InstallStopSignalHandlers();

// Wall-clock microseconds since the epoch.
int64_t WallUtime();

class HeartbeatPublisher {
 public:
  HeartbeatPublisher(lcm::LCM& lcm, std::string process, std::string robot_id = "");
  // Publishes when at least period_s of wall time passed since the last one;
  // `utime` is the stamp to use (sim time under the simulator).
  void MaybePublish(int64_t utime, double period_s = 1.0);

 private:
  lcm::LCM& lcm_;
  std::string process_;
  std::string robot_id_;
  std::string host_;
  int64_t seq_ = 0;
  std::chrono::steady_clock::time_point start_;
  std::chrono::steady_clock::time_point last_;
  bool published_ = false;
};

// Application-layer message drop (issue 5 item 8, `tests/fleet_run.sh --fault drop20`).
// Every executable that links this library has lcm_subscribe() wrapped at link time
// (core/CMakeLists.txt: --wrap=lcm_subscribe), so every handler a node subscribes, typed or
// raw, is called through a filter that discards `percent` % of the messages it receives,
// from a seeded generator. Without configuration (percent 0) it passes everything through.
struct MessageDropOptions {
  double percent = 0.0;  // share of received messages discarded, in [0, 100]
  uint64_t seed = 1;
  // Channels never dropped (an LCM-anchored regex): the simulated robot's body (clock,
  // sensors, drive), which on a real robot is a local driver, not the network. Dropping them
  // would only slow the lockstep simulator (it resends its clock every 0.2 s wall).
  std::string exempt_regex = "SIM_CLOCK|(ODOM|SONAR|LASER|GROUND_TRUTH|DRIVE)_.*";
};

struct MessageDropCounts {
  int64_t received = 0;  // deliveries to handlers on channels that may be dropped
  int64_t dropped = 0;   // of those, discarded
  int64_t exempt = 0;    // deliveries on exempt channels (never dropped)
};

// SONARFLEET_DROP_PERCENT (a number in [0, 100]) and SONARFLEET_DROP_SEED (an unsigned
// integer) from the environment; unset means no drop. Fails naming the variable and value.
Result<MessageDropOptions> MessageDropOptionsFromEnvironment();

// Replaces the options (and restarts the generator and the counts). The environment is
// read at the first lcm_subscribe() unless this was called before; a bad value there makes
// the process print the reason and exit with status 2. When percent > 0 the process
// prints its counts to stderr at exit ("sonarfleet-drop: ...").
void ConfigureMessageDrop(const MessageDropOptions& options);
MessageDropCounts GetMessageDropCounts();

}  // namespace sonarfleet::bridge
