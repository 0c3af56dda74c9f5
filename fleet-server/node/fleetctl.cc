#include "fleet-server/node/fleetctl.h"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <lcm/lcm-cpp.hpp>
#include <map>
#include <sonarfleet/robot_status_t.hpp>
#include <sonarfleet/sim_clock_t.hpp>
#include <sonarfleet/task_command_t.hpp>
#include <sonarfleet/task_status_t.hpp>
#include <sonarfleet/task_t.hpp>

#include "core/bridge/auth.h"
#include "core/bridge/channels.h"
#include "core/bridge/decode.h"
#include "core/bridge/fleet_clock.h"
#include "core/bridge/process_support.h"
#include "core/common/flags.h"
#include "core/io/fleet_key_io.h"

namespace sonarfleet::server {
namespace {

namespace ch = bridge::channels;

// Listens for `seconds` (wall time), collecting what `on` wants; returns false on LCM failure.
template <typename F>
bool Listen(lcm::LCM& lcm, double seconds, F&& stop_early) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  while (std::chrono::steady_clock::now() < end) {
    if (lcm.handleTimeout(20) < 0) return false;
    if (stop_early()) break;
  }
  return true;
}

struct Common {
  std::string url, key_file;
  bool json = false;
};

const char* TaskStateName(int8_t s) {
  switch (s) {
    case task_status_t::TASK_QUEUED: return "queued";
    case task_status_t::TASK_ASSIGNED: return "assigned";
    case task_status_t::TASK_ACTIVE: return "active";
    case task_status_t::TASK_PAUSED: return "paused";
    case task_status_t::TASK_SUCCEEDED: return "done";
    case task_status_t::TASK_FAILED: return "failed";
    case task_status_t::TASK_CANCELED: return "canceled";
    case task_status_t::TASK_REJECTED: return "rejected";
  }
  return "?";
}

std::string JsonString(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    if (static_cast<unsigned char>(c) < 0x20) continue;
    out += c;
  }
  return out + "\"";
}

// The operator key from --key (role operator).
Result<security::FleetKey> OperatorKey(const std::string& path) {
  if (path.empty()) return Result<security::FleetKey>::Failure("--key KEYS.yaml is required to sign");
  auto keys = io::LoadKeyring(path);
  if (!keys) return Result<security::FleetKey>::Failure(keys.error());
  const security::FleetKey* k = keys->FirstWithRole(security::KeyRole::kOperator);
  if (!k) return Result<security::FleetKey>::Failure(path + ": no key with role operator");
  return *k;
}

// Publishes a signed message and waits for the TASK_STATUS of `task_id`.
struct StatusWaiter {
  std::string task_id;
  std::optional<task_status_t> status;
  void On(const lcm::ReceiveBuffer* rbuf, const std::string& channel) {
    auto s = bridge::Decode<task_status_t>(rbuf, channel);
    if (s && s->task_id == task_id) status = *s;
  }
};

}  // namespace

int FleetctlKeygen(int argc, char** argv) {
  Flags flags(argc, argv);
  const std::string out = flags.String("out", "");
  if (const std::string e = flags.Errors(); !e.empty() || out.empty()) {
    std::fprintf(stderr, "fleetctl keygen: %s\nusage: fleetctl keygen --out KEYS.yaml\n",
                 e.empty() ? "--out is required" : e.c_str());
    return 2;
  }
  security::Keyring ring;
  int id = 1;
  for (auto role : {security::KeyRole::kServer, security::KeyRole::kOperator, security::KeyRole::kRig})
    ring.Add({id++, role, security::RandomSecret()});
  if (auto s = io::SaveKeyring(ring, out); !s) {
    std::fprintf(stderr, "fleetctl keygen: %s\n", s.error().c_str());
    return 1;
  }
  std::printf("wrote %s (server, operator and rig keys; copy it to the server, the robots and the teacher's machine)\n",
              out.c_str());
  return 0;
}

int FleetctlSubmit(int argc, char** argv) {
  Flags flags(argc, argv, {"json", "no-wait"});
  task_t t{};
  t.task_id = flags.String("id", "");
  t.target.x_m = flags.Double("x", std::nan(""));
  t.target.y_m = flags.Double("y", std::nan(""));
  t.target.theta_rad = flags.Double("theta", 0.0);
  t.priority = static_cast<int32_t>(flags.Int("priority", 0));
  t.tolerance_xy_m = flags.Double("tolerance", 0.25);
  t.tolerance_theta_rad = -1;
  t.robot_id = flags.String("robot", "");
  t.description = flags.String("description", "");
  const double deadline_s = flags.Double("deadline-s", 0.0);
  const std::string url = flags.String("url", "");
  const std::string key_file = flags.String("key", "");
  const double wait_s = flags.Double("wait-s", 5.0);
  const bool no_wait = flags.Bool("no-wait");
  const bool json = flags.Bool("json");
  if (const std::string e = flags.Errors(); !e.empty() || t.task_id.empty()) {
    std::fprintf(stderr,
                 "fleetctl submit: %s\nusage: fleetctl submit --id ID --x X --y Y [--theta RAD] [--priority P]\n"
                 "       [--robot R] [--tolerance M] [--deadline-s S] [--description TEXT] --key KEYS.yaml\n",
                 e.empty() ? "--id is required" : e.c_str());
    return 2;
  }
  auto key = OperatorKey(key_file);
  if (!key) {
    std::fprintf(stderr, "fleetctl submit: %s\n", key.error().c_str());
    return 1;
  }
  lcm::LCM lcm(url);
  if (!lcm.good()) {
    std::fprintf(stderr, "fleetctl: cannot open LCM (url '%s')\n", url.c_str());
    return 1;
  }
  bridge::SimOrWallClock clock;
  lcm.subscribe(ch::kSimClock, &bridge::SimOrWallClock::OnClock, &clock);
  StatusWaiter waiter{t.task_id, {}};
  lcm.subscribe(ch::kTaskStatus, &StatusWaiter::On, &waiter);
  Listen(lcm, 0.3, [] { return false; });
  t.utime = clock.Now();
  if (deadline_s > 0) t.deadline_utime = t.utime + static_cast<int64_t>(deadline_s * 1e6);
  bridge::Sign(&t, *key, bridge::WallUtime(), clock.Now());
  lcm.publish(ch::kTaskSubmit, &t);
  if (no_wait) return 0;
  Listen(lcm, wait_s, [&] { return waiter.status && waiter.status->utime >= t.utime; });
  if (!waiter.status) {
    std::fprintf(stderr, "fleetctl submit: no answer from a fleet server within %.1f s\n", wait_s);
    return 1;
  }
  const task_status_t& s = *waiter.status;
  if (json) {
    std::printf("{\"task_id\": %s, \"state\": \"%s\", \"detail\": %s}\n", JsonString(s.task_id).c_str(),
                TaskStateName(s.state), JsonString(s.detail).c_str());
  } else {
    std::printf("task %s: %s%s%s\n", s.task_id.c_str(), TaskStateName(s.state), s.detail.empty() ? "" : ": ",
                s.detail.c_str());
  }
  return s.state == task_status_t::TASK_REJECTED ? 1 : 0;
}

int FleetctlTaskCommand(int argc, char** argv) {
  Flags flags(argc, argv);
  const std::string verb = argv[0];
  task_command_t c{};
  c.command = verb == "cancel" ? task_command_t::CMD_CANCEL
              : verb == "pause" ? task_command_t::CMD_PAUSE
                                : task_command_t::CMD_RESUME;
  c.task_id = flags.String("id", "");
  c.robot_id = flags.String("robot", "");
  const std::string url = flags.String("url", "");
  const std::string key_file = flags.String("key", "");
  const bool all = !flags.positional().empty() && flags.positional()[0] == "all";
  if (const std::string e = flags.Errors(); !e.empty() || (c.task_id.empty() && c.robot_id.empty() && !all)) {
    std::fprintf(stderr, "fleetctl %s: %s\nusage: fleetctl %s --id TASK | --robot R | all --key KEYS.yaml\n",
                 verb.c_str(), e.empty() ? "say which task" : e.c_str(), verb.c_str());
    return 2;
  }
  auto key = OperatorKey(key_file);
  if (!key) {
    std::fprintf(stderr, "fleetctl %s: %s\n", verb.c_str(), key.error().c_str());
    return 1;
  }
  lcm::LCM lcm(url);
  if (!lcm.good()) return 1;
  bridge::SimOrWallClock clock;
  lcm.subscribe(ch::kSimClock, &bridge::SimOrWallClock::OnClock, &clock);
  Listen(lcm, 0.3, [] { return false; });
  c.utime = clock.Now();
  bridge::Sign(&c, *key, bridge::WallUtime(), clock.Now());
  lcm.publish(ch::kTaskCommand, &c);
  std::printf("sent %s for %s\n", verb.c_str(), all ? "every unfinished task" : (c.task_id.empty() ? ("robot " + c.robot_id).c_str() : c.task_id.c_str()));
  return 0;
}

int FleetctlRobots(int argc, char** argv) {
  Flags flags(argc, argv, {"json"});
  const std::string url = flags.String("url", "");
  const double listen_s = flags.Double("listen-s", 1.5);
  const bool json = flags.Bool("json");
  if (const std::string e = flags.Errors(); !e.empty()) {
    std::fprintf(stderr, "fleetctl robots: %s\nusage: fleetctl robots [--json] [--listen-s S]\n", e.c_str());
    return 2;
  }
  lcm::LCM lcm(url);
  if (!lcm.good()) return 1;
  struct Seen {
    std::map<std::string, robot_status_t> status;
    int64_t newest = 0;
    void On(const lcm::ReceiveBuffer* rbuf, const std::string& channel) {
      auto s = bridge::Decode<robot_status_t>(rbuf, channel);
      if (!s || ch::RobotIdFromChannel(ch::kind::kStatus, channel) != s->robot_id) return;
      status[s->robot_id] = *s;
      newest = std::max(newest, s->utime);
    }
  } seen;
  lcm.subscribe(ch::RobotRegex(ch::kind::kStatus), &Seen::On, &seen);
  Listen(lcm, listen_s, [] { return false; });
  static const char* kLoc[] = {"?", "initializing", "lost", "converging", "localized"};
  static const char* kNav[] = {"?", "idle", "planning", "following", "avoiding", "waiting", "stuck", "paused", "stopped", "arrived"};
  auto loc = [](int8_t v) { return v >= 0 && v <= 4 ? kLoc[v] : "?"; };
  auto nav = [](int8_t v) { return v >= 0 && v <= 9 ? kNav[v] : "?"; };
  if (json) {
    std::printf("[");
    bool first = true;
    for (const auto& [id, s] : seen.status) {
      std::printf("%s{\"id\": %s, \"x\": %.3f, \"y\": %.3f, \"theta\": %.3f, \"localization\": \"%s\", \"navigation\": \"%s\", "
                  "\"task\": %s, \"battery\": %.2f, \"age_s\": %.2f}",
                  first ? "" : ", ", JsonString(id).c_str(), s.pose.x_m, s.pose.y_m, s.pose.theta_rad,
                  loc(s.localization_state), nav(s.navigation_state), JsonString(s.task_id).c_str(),
                  s.battery_fraction, (seen.newest - s.utime) * 1e-6);
      first = false;
    }
    std::printf("]\n");
    return 0;
  }
  std::printf("%-8s %8s %8s %7s  %-12s %-10s %-14s %7s %9s\n", "robot", "x (m)", "y (m)", "th(deg)", "localization",
              "state", "task", "battery", "last seen");
  for (const auto& [id, s] : seen.status) {
    char battery[16];
    if (s.battery_fraction < 0) std::snprintf(battery, sizeof(battery), "-");
    else std::snprintf(battery, sizeof(battery), "%.0f%%", s.battery_fraction * 100);
    std::printf("%-8s %8.2f %8.2f %7.1f  %-12s %-10s %-14s %7s %7.1f s\n", id.c_str(), s.pose.x_m, s.pose.y_m,
                s.pose.theta_rad * 180 / M_PI, loc(s.localization_state), nav(s.navigation_state),
                s.task_id.empty() ? "-" : s.task_id.c_str(), battery, (seen.newest - s.utime) * 1e-6);
  }
  if (seen.status.empty()) std::printf("(no robot reported within %.1f s)\n", listen_s);
  return 0;
}

int FleetctlTasks(int argc, char** argv) {
  Flags flags(argc, argv, {"json"});
  const std::string url = flags.String("url", "");
  const double listen_s = flags.Double("listen-s", 1.5);
  const bool json = flags.Bool("json");
  if (const std::string e = flags.Errors(); !e.empty()) {
    std::fprintf(stderr, "fleetctl tasks: %s\nusage: fleetctl tasks [--json] [--listen-s S]\n", e.c_str());
    return 2;
  }
  lcm::LCM lcm(url);
  if (!lcm.good()) return 1;
  struct Seen {
    std::map<std::string, task_status_t> tasks;
    void On(const lcm::ReceiveBuffer* rbuf, const std::string& channel) {
      auto s = bridge::Decode<task_status_t>(rbuf, channel);
      if (s && (!tasks.count(s->task_id) || tasks[s->task_id].utime <= s->utime)) tasks[s->task_id] = *s;
    }
  } seen;
  lcm.subscribe(ch::kTaskStatus, &Seen::On, &seen);
  Listen(lcm, listen_s, [] { return false; });
  if (json) {
    std::printf("[");
    bool first = true;
    for (const auto& [id, s] : seen.tasks) {
      std::printf("%s{\"task_id\": %s, \"state\": \"%s\", \"robot\": %s, \"attempts\": %d, \"detail\": %s}", first ? "" : ", ",
                  JsonString(id).c_str(), TaskStateName(s.state), JsonString(s.robot_id).c_str(), s.attempts,
                  JsonString(s.detail).c_str());
      first = false;
    }
    std::printf("]\n");
    return 0;
  }
  std::printf("%-16s %-10s %-8s %8s %9s  %s\n", "task", "state", "robot", "attempts", "remaining", "detail");
  for (const auto& [id, s] : seen.tasks) {
    char remaining[16] = "-";
    if (s.distance_remaining_m >= 0) std::snprintf(remaining, sizeof(remaining), "%.1f m", s.distance_remaining_m);
    std::printf("%-16s %-10s %-8s %8d %9s  %s\n", id.c_str(), TaskStateName(s.state),
                s.robot_id.empty() ? "-" : s.robot_id.c_str(), s.attempts, remaining, s.detail.c_str());
  }
  std::printf("(unfinished tasks are repeated every second; finished ones appear when they change)\n");
  return 0;
}

}  // namespace sonarfleet::server
