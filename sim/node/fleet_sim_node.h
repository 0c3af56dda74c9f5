#pragma once
// fleet-sim over LCM: publishes every robot's odometry, sonar, laser and ground truth
// on its own channels, obeys DRIVE_<id> commands, publishes SIM_CLOCK and SIM_EVENT.
// In lockstep mode it waits at every control tick for a drive command from each robot
// stamped with that tick's time, so runs are deterministic at any machine speed.
#include <lcm/lcm-cpp.hpp>

#include <atomic>
#include <string>
#include <vector>

#include "core/common/counters.h"
#include "sim/engine/fleet_simulator.h"

namespace sonarfleet::sim {

struct FleetSimNodeOptions {
  bool lockstep = false;
  double speed = 1.0;              // sim seconds per wall second (a cap in lockstep); <= 0: as fast as possible
  double duration_s = 0.0;         // stop after this much sim time; 0 = run until stopped
  double control_period_s = 0.05;  // SIM_CLOCK period and lockstep tick
  double resend_clock_s = 0.2;     // lockstep: republish the clock while waiting (lost packets)
  double stall_warning_s = 10.0;   // lockstep: say which robots it waits for
  bool quiet = false;
};

class FleetSimNode {
 public:
  FleetSimNode(lcm::LCM& lcm, FleetSimulator& sim, const FleetSimNodeOptions& options);
  // Runs until the duration is reached or `stop` is set. Returns 0.
  int Run(const std::atomic<bool>& stop);
  const Counters& rejected() const { return rejected_; }
  double measured_real_time_factor() const { return real_time_factor_; }

 private:
  void OnDrive(const lcm::ReceiveBuffer* rbuf, const std::string& channel);
  void Publish(const StepOutput& out);
  void PublishClock();
  void PublishEvent(int robot, int8_t type, int other, const geometry::Pose2& pose, const std::string& detail);
  bool WaitForTick(const std::atomic<bool>& stop);

  lcm::LCM& lcm_;
  FleetSimulator& sim_;
  FleetSimNodeOptions options_;
  std::vector<std::string> ids_;
  std::vector<std::string> odom_ch_, sonar_ch_, laser_ch_, truth_ch_;
  std::vector<int64_t> last_drive_utime_;
  Counters rejected_;
  double real_time_factor_ = 0.0;
};

}  // namespace sonarfleet::sim
