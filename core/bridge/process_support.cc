#include "core/bridge/process_support.h"

#include <unistd.h>

#include <csignal>
#include <sonarfleet/heartbeat_t.hpp>

#include "core/bridge/channels.h"

namespace sonarfleet::bridge {

namespace {
std::atomic<bool> g_stop{false};
extern "C" void OnStopSignal(int) { g_stop.store(true); }
}  // namespace

std::atomic<bool>& InstallStopSignalHandlers() {
  std::signal(SIGINT, OnStopSignal);
  std::signal(SIGTERM, OnStopSignal);
  return g_stop;
}

int64_t WallUtime() {
  return std::chrono::duration_cast<std::chrono::microseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

HeartbeatPublisher::HeartbeatPublisher(lcm::LCM& lcm, std::string process, std::string robot_id)
    : lcm_(lcm), process_(std::move(process)), robot_id_(std::move(robot_id)),
      start_(std::chrono::steady_clock::now()), last_(start_) {
  char name[256] = {0};
  if (gethostname(name, sizeof(name) - 1) == 0) host_ = name;
}

void HeartbeatPublisher::MaybePublish(int64_t utime, double period_s) {
  const auto now = std::chrono::steady_clock::now();
  if (published_ && std::chrono::duration<double>(now - last_).count() < period_s) return;
  published_ = true;
  last_ = now;
  heartbeat_t hb;
  hb.utime = utime;
  hb.process = process_;
  hb.robot_id = robot_id_;
  hb.host = host_;
  hb.pid = static_cast<int32_t>(getpid());
  hb.seq = ++seq_;
  hb.uptime_s = std::chrono::duration<double>(now - start_).count();
  hb.version = SONARFLEET_VERSION;
  lcm_.publish(channels::kHeartbeat, &hb);
}

}  // namespace sonarfleet::bridge
