#pragma once
// sim-wander: drives one simulated robot with control::Wander. It answers every
// SIM_CLOCK with one DRIVE command stamped with the clock's time, which is what the
// simulator's lockstep mode waits for.
#include <lcm/lcm-cpp.hpp>

#include <string>

#include "core/common/counters.h"
#include "core/control/wander.h"

namespace sonarfleet::sim {

class WanderNode {
 public:
  WanderNode(lcm::LCM& lcm, std::string robot_id, control::Wander wander);
  const Counters& rejected() const { return rejected_; }
  int64_t commands_sent() const { return commands_sent_; }

 private:
  void OnSonar(const lcm::ReceiveBuffer* rbuf, const std::string& channel);
  void OnOdometry(const lcm::ReceiveBuffer* rbuf, const std::string& channel);
  void OnClock(const lcm::ReceiveBuffer* rbuf, const std::string& channel);

  lcm::LCM& lcm_;
  std::string robot_id_;
  std::string drive_channel_;
  control::Wander wander_;
  Counters rejected_;
  int64_t last_clock_utime_ = -1;
  kinematics::Twist last_command_;
  int64_t commands_sent_ = 0;
};

}  // namespace sonarfleet::sim
