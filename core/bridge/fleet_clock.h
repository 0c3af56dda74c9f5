#pragma once
// The fleet's clock as a process outside the simulator sees it: the simulator's time once a
// SIM_CLOCK message is heard, else the wall clock. Subscribe OnClock to channels::kSimClock.
#include <lcm/lcm-cpp.hpp>

#include <algorithm>
#include <cstdint>
#include <sonarfleet/sim_clock_t.hpp>
#include <string>

#include "core/bridge/decode.h"
#include "core/bridge/process_support.h"

namespace sonarfleet::bridge {

struct SimOrWallClock {
  int64_t sim_utime = -1;  // newest SIM_CLOCK time, -1 before the first
  void OnClock(const lcm::ReceiveBuffer* rbuf, const std::string& channel) {
    if (auto c = Decode<sim_clock_t>(rbuf, channel)) sim_utime = std::max(sim_utime, c->utime);
  }
  bool simulated() const { return sim_utime >= 0; }
  int64_t Now() const { return simulated() ? sim_utime : WallUtime(); }
};

}  // namespace sonarfleet::bridge
