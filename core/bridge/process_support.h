#pragma once
// What every sonarfleet process needs around its node: a clean stop on SIGINT/SIGTERM
// and a 1 Hz heartbeat.
#include <lcm/lcm-cpp.hpp>

#include <atomic>
#include <chrono>
#include <cstdint>
#include <string>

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

}  // namespace sonarfleet::bridge
