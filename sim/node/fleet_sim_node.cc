#include "sim/node/fleet_sim_node.h"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <sonarfleet/drive_command_t.hpp>
#include <sonarfleet/sim_clock_t.hpp>
#include <sonarfleet/sim_event_t.hpp>
#include <thread>

#include "core/bridge/channels.h"
#include "core/bridge/decode.h"
#include "core/bridge/process_support.h"
#include "core/bridge/sensor_conversions.h"

namespace sonarfleet::sim {

namespace ch = bridge::channels;
using Clock = std::chrono::steady_clock;

FleetSimNode::FleetSimNode(lcm::LCM& lcm, FleetSimulator& sim, const FleetSimNodeOptions& options)
    : lcm_(lcm), sim_(sim), options_(options) {
  for (const WorldRobot& r : sim_.world().robots) {
    ids_.push_back(r.id);
    odom_ch_.push_back(ch::Odometry(r.id));
    sonar_ch_.push_back(ch::Sonar(r.id));
    laser_ch_.push_back(ch::Laser(r.id));
    truth_ch_.push_back(ch::GroundTruth(r.id));
  }
  last_drive_utime_.assign(ids_.size(), -1);
  lcm_.subscribe(ch::RobotRegex(ch::kind::kDrive), &FleetSimNode::OnDrive, this);
}

void FleetSimNode::PublishEvent(int robot, int8_t type, int other, const geometry::Pose2& pose,
                                const std::string& detail) {
  sim_event_t e;
  e.utime = sim_.utime();
  e.robot_id = robot >= 0 ? ids_[robot] : "";
  e.type = type;
  e.other_robot_id = other >= 0 ? ids_[other] : "";
  e.pose = bridge::ToLcm(pose);
  e.detail = detail;
  lcm_.publish(ch::kSimEvent, &e);
}

void FleetSimNode::OnDrive(const lcm::ReceiveBuffer* rbuf, const std::string& channel) {
  // Runs inside LCM's C callback: nothing may throw out of here.
  try {
    auto id = ch::RobotIdFromChannel(ch::kind::kDrive, channel);
    const int robot = id ? sim_.RobotIndex(*id) : -1;
    if (robot < 0) {
      rejected_.Increment("unknown_robot");
      return;
    }
    auto msg = bridge::Decode<drive_command_t>(rbuf, channel);
    if (!msg) {
      rejected_.Increment("malformed");
      PublishEvent(robot, sim_event_t::EVENT_BAD_COMMAND, -1, sim_.state(robot).pose, msg.error());
      return;
    }
    if (msg->robot_id != *id) {
      rejected_.Increment("robot_id_mismatch");
      PublishEvent(robot, sim_event_t::EVENT_BAD_COMMAND, -1, sim_.state(robot).pose,
                   channel + ": robot_id '" + msg->robot_id + "' does not match the channel");
      return;
    }
    if (options_.lockstep && msg->utime > sim_.utime()) {
      // A lockstep answer is stamped with the tick it answers; a later stamp would ack
      // ticks the sender has not seen.
      rejected_.Increment("future_stamp");
      return;
    }
    auto twist = bridge::FromLcm(*msg);
    if (!twist || !sim_.SetCommand(robot, *twist)) {
      rejected_.Increment("nan");
      PublishEvent(robot, sim_event_t::EVENT_BAD_COMMAND, -1, sim_.state(robot).pose,
                   channel + ": " + (twist ? std::string("rejected") : twist.error()));
      return;
    }
    last_drive_utime_[robot] = std::max(last_drive_utime_[robot], msg->utime);
  } catch (const std::exception& e) {
    rejected_.Increment("exception");
    std::fprintf(stderr, "fleet-sim: error handling %s: %s\n", channel.c_str(), e.what());
  }
}

void FleetSimNode::PublishClock() {
  sim_clock_t c;
  c.utime = sim_.utime();
  c.step = sim_.step_count();
  c.dt_us = sim_.dt_us();
  c.lockstep = options_.lockstep;
  c.real_time_factor = real_time_factor_;
  c.num_robots = sim_.num_robots();
  lcm_.publish(ch::kSimClock, &c);
}

void FleetSimNode::Publish(const StepOutput& out) {
  for (const auto& [i, m] : out.odometry) {
    auto msg = bridge::ToLcm(m, ids_[i]);
    lcm_.publish(odom_ch_[i], &msg);
  }
  for (const auto& [i, m] : out.sonar) {
    auto msg = bridge::ToLcm(m, ids_[i]);
    lcm_.publish(sonar_ch_[i], &msg);
  }
  for (const auto& [i, m] : out.laser) {
    auto msg = bridge::ToLcm(m, ids_[i]);
    lcm_.publish(laser_ch_[i], &msg);
  }
  for (const auto& [i, m] : out.ground_truth) {
    auto msg = bridge::ToLcm(m, ids_[i]);
    lcm_.publish(truth_ch_[i], &msg);
  }
  for (const SimEvent& e : out.events) {
    int8_t type = sim_event_t::EVENT_UNKNOWN;
    switch (e.type) {
      case SimEvent::Type::kCollisionWall: type = sim_event_t::EVENT_COLLISION_WALL; break;
      case SimEvent::Type::kCollisionRobot: type = sim_event_t::EVENT_COLLISION_ROBOT; break;
      case SimEvent::Type::kWatchdogStop: type = sim_event_t::EVENT_WATCHDOG_STOP; break;
      case SimEvent::Type::kWatchdogResume: type = sim_event_t::EVENT_WATCHDOG_RESUME; break;
    }
    PublishEvent(e.robot, type, e.other_robot, e.pose, "");
  }
}

bool FleetSimNode::WaitForTick(const std::atomic<bool>& stop) {
  const int64_t tick = sim_.utime();
  const auto start = Clock::now();
  auto last_send = start;
  auto last_warning = start;
  while (!stop.load()) {
    bool all = true;
    for (int64_t u : last_drive_utime_) all = all && u >= tick;
    if (all) return true;
    lcm_.handleTimeout(20);
    const auto now = Clock::now();
    if (std::chrono::duration<double>(now - last_send).count() > options_.resend_clock_s) {
      PublishClock();
      last_send = now;
    }
    if (std::chrono::duration<double>(now - last_warning).count() > options_.stall_warning_s) {
      std::string waiting;
      for (size_t i = 0; i < ids_.size(); ++i)
        if (last_drive_utime_[i] < tick) waiting += " " + ids_[i];
      std::fprintf(stderr, "fleet-sim: lockstep: waiting for DRIVE from%s at t=%.2f s\n", waiting.c_str(),
                   tick * 1e-6);
      last_warning = now;
    }
  }
  return false;
}

int FleetSimNode::Run(const std::atomic<bool>& stop) {
  bridge::HeartbeatPublisher heartbeat(lcm_, "fleet-sim");
  const int64_t control_steps =
      std::max<int64_t>(1, std::llround(options_.control_period_s * 1e6 / static_cast<double>(sim_.dt_us())));
  const int64_t start_utime = sim_.utime();
  const int64_t end_utime = start_utime + static_cast<int64_t>(options_.duration_s * 1e6);
  const auto wall_start = Clock::now();
  auto rtf_wall = wall_start;
  int64_t rtf_utime = start_utime;
  StepOutput out;
  while (!stop.load() && (options_.duration_s <= 0 || sim_.utime() < end_utime)) {
    if (sim_.step_count() % control_steps == 0) {
      PublishClock();
      heartbeat.MaybePublish(sim_.utime());
      if (options_.lockstep && !WaitForTick(stop)) break;
      const auto now = Clock::now();
      const double wall = std::chrono::duration<double>(now - rtf_wall).count();
      if (wall > 1.0) {
        real_time_factor_ = (sim_.utime() - rtf_utime) * 1e-6 / wall;
        rtf_wall = now;
        rtf_utime = sim_.utime();
      }
    }
    if (!options_.lockstep) {
      while (lcm_.handleTimeout(0) > 0) {
      }
    }
    if (options_.speed > 0) {
      // Pace against the wall clock. Real time: serve commands while waiting. Lockstep:
      // only sleep (commands are taken at ticks), so a speed cap keeps observers such
      // as lcm-logger from falling behind without changing the run.
      const auto due = wall_start + std::chrono::microseconds(static_cast<int64_t>(
                                        (sim_.utime() - start_utime) / options_.speed));
      if (options_.lockstep) {
        std::this_thread::sleep_until(due);
      } else {
        while (!stop.load()) {
          const auto now = Clock::now();
          if (now >= due) break;
          const int ms = static_cast<int>(std::chrono::duration_cast<std::chrono::milliseconds>(due - now).count());
          if (ms <= 0) {
            std::this_thread::sleep_until(due);
            break;
          }
          lcm_.handleTimeout(ms);
        }
      }
    }
    out.Clear();
    sim_.Step(&out);
    Publish(out);
  }
  PublishClock();
  const double wall = std::chrono::duration<double>(Clock::now() - wall_start).count();
  if (!options_.quiet) {
    std::fprintf(stderr, "fleet-sim: %.1f s sim in %.1f s wall (%.1fx), %d robots, rejected inputs: %s\n",
                 (sim_.utime() - start_utime) * 1e-6, wall, wall > 0 ? (sim_.utime() - start_utime) * 1e-6 / wall : 0.0,
                 sim_.num_robots(), rejected_.ToString().c_str());
  }
  return 0;
}

}  // namespace sonarfleet::sim
