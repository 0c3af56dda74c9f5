#include "sim/node/wander_node.h"

#include <cstdio>
#include <sonarfleet/drive_command_t.hpp>
#include <sonarfleet/odometry_t.hpp>
#include <sonarfleet/sim_clock_t.hpp>
#include <sonarfleet/sonar_scan_t.hpp>

#include "core/bridge/channels.h"
#include "core/bridge/decode.h"
#include "core/bridge/sensor_conversions.h"

namespace sonarfleet::sim {

namespace ch = bridge::channels;

WanderNode::WanderNode(lcm::LCM& lcm, std::string robot_id, control::Wander wander)
    : lcm_(lcm), robot_id_(std::move(robot_id)), drive_channel_(ch::Drive(robot_id_)), wander_(std::move(wander)) {
  lcm_.subscribe(ch::Sonar(robot_id_), &WanderNode::OnSonar, this);
  lcm_.subscribe(ch::Odometry(robot_id_), &WanderNode::OnOdometry, this);
  lcm_.subscribe(ch::kSimClock, &WanderNode::OnClock, this);
}

void WanderNode::OnSonar(const lcm::ReceiveBuffer* rbuf, const std::string& channel) {
  auto msg = bridge::Decode<sonar_scan_t>(rbuf, channel);
  auto scan = msg ? bridge::FromLcm(*msg) : Result<sensors::SonarScan>::Failure(msg.error());
  if (!scan) {
    rejected_.Increment("malformed");
    std::fprintf(stderr, "sim-wander %s: %s\n", robot_id_.c_str(), scan.error().c_str());
    return;
  }
  wander_.OnSonar(*scan);
}

void WanderNode::OnOdometry(const lcm::ReceiveBuffer* rbuf, const std::string& channel) {
  auto msg = bridge::Decode<odometry_t>(rbuf, channel);
  auto odom = msg ? bridge::FromLcm(*msg) : Result<sensors::OdometryMeasurement>::Failure(msg.error());
  if (!odom) {
    rejected_.Increment("malformed");
    return;
  }
  wander_.OnOdometry(*odom);
}

void WanderNode::OnClock(const lcm::ReceiveBuffer* rbuf, const std::string& channel) {
  auto clock = bridge::Decode<sim_clock_t>(rbuf, channel);
  if (!clock) {
    rejected_.Increment("malformed");
    return;
  }
  // A repeated clock (the simulator resends while waiting) gets the same answer again.
  if (clock->utime > last_clock_utime_) {
    last_command_ = wander_.Command(clock->utime);
    last_clock_utime_ = clock->utime;
  } else if (clock->utime < last_clock_utime_) {
    return;  // stale
  }
  auto cmd = bridge::ToLcm(last_command_, clock->utime, robot_id_);
  lcm_.publish(drive_channel_, &cmd);
  ++commands_sent_;
}

}  // namespace sonarfleet::sim
