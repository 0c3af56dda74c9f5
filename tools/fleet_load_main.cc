// fleet-load --robots N --map MAP.yaml [--fleet-key KEYS.yaml] [--server-pid PID]
//            [--rate-hz 10] [--task-rate-hz 1] [--task-drive-s 3] [--warmup-s 3] [--window-s 10]
//            [--max-cpu-pct 90] [--seed 1] [--url URL]
// Load generator of the server-scale benchmark (docs/server-scale.md): N simulated robots
// publishing STATUS_<id> at --rate-hz and HEARTBEAT at 1 Hz, plus signed tasks (with
// --fleet-key) that the robots "drive" for --task-drive-s. After --warmup-s it measures
// for --window-s: directives per robot, task latencies and, with --server-pid, the
// server's CPU, RSS and socket drops (from /proc: run it in the server's network
// namespace, i.e. inside the same scripts/isolated). Prints ONE JSON line with
// "handled": true/false and the reasons. Exit 0 when handled, 3 when not, 1/2 on errors.
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <lcm/lcm-cpp.hpp>
#include <random>
#include <thread>

#include "core/bridge/process_support.h"
#include "core/common/flags.h"
#include "core/io/fleet_key_io.h"
#include "core/io/map_io.h"
#include "core/planning/costmap.h"
#include "tools/load/fleet_load.h"
#include "tools/load/proc_stats.h"
#include "tools/load/verdict.h"

using namespace sonarfleet;

namespace {

// `n` random free cells' centres (seeded), as the server's costmap classes them.
std::vector<Eigen::Vector2d> FreePoints(const planning::Costmap& costmap, int n, std::mt19937_64& rng) {
  std::vector<Eigen::Vector2d> out;
  std::uniform_int_distribution<int> x(0, costmap.width() - 1), y(0, costmap.height() - 1);
  for (int tries = 0; static_cast<int>(out.size()) < n && tries < 1000 * n; ++tries) {
    const int cx = x(rng), cy = y(rng);
    if (costmap.Class(cx, cy) == planning::CellClass::kFree) out.push_back(costmap.geometry().CellCenter(cx, cy));
  }
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  Flags flags(argc, argv, {"help"});
  if (flags.Has("help")) {
    std::printf("usage: fleet-load --robots N --map MAP.yaml [--fleet-key KEYS.yaml] [--server-pid PID] [--rate-hz 10]\n"
                "       [--task-rate-hz 1] [--task-drive-s 3] [--warmup-s 3] [--window-s 10] [--max-cpu-pct 90]\n"
                "       [--seed 1] [--url URL]\n");
    return 0;
  }
  tools::FleetLoadOptions options;
  options.robots = static_cast<int>(flags.Int("robots", 0));
  options.status_rate_hz = flags.Double("rate-hz", options.status_rate_hz);
  options.task_rate_hz = flags.Double("task-rate-hz", options.task_rate_hz);
  options.task_drive_s = flags.Double("task-drive-s", options.task_drive_s);
  const std::string map_path = flags.String("map", "");
  const std::string key_path = flags.String("fleet-key", "");
  const int server_pid = static_cast<int>(flags.Int("server-pid", 0));
  const double warmup_s = flags.Double("warmup-s", 3.0);
  const double window_s = flags.Double("window-s", 10.0);
  tools::VerdictOptions verdict_options;
  verdict_options.max_cpu_pct = flags.Double("max-cpu-pct", verdict_options.max_cpu_pct);
  const auto seed = static_cast<uint64_t>(flags.Int("seed", 1));
  const std::string url = flags.String("url", "");
  if (const std::string e = flags.Errors(); !e.empty()) {
    std::fprintf(stderr, "fleet-load: %s\n", e.c_str());
    return 2;
  }
  if (options.robots < 1 || options.robots > 100000 || map_path.empty() || !(options.status_rate_hz > 0) ||
      !(options.task_rate_hz >= 0) || !(options.task_drive_s >= 0) || !(warmup_s >= 0) || !(window_s > 0)) {
    std::fprintf(stderr, "fleet-load: need --robots 1..100000, --map, and positive rates and durations\n");
    return 2;
  }
  auto map = io::LoadRosMap(map_path);
  if (!map) {
    std::fprintf(stderr, "fleet-load: %s\n", map.error().c_str());
    return 1;
  }
  std::optional<security::FleetKey> key;
  if (!key_path.empty()) {
    auto keys = io::LoadKeyring(key_path);
    if (!keys) {
      std::fprintf(stderr, "fleet-load: %s\n", keys.error().c_str());
      return 1;
    }
    const security::FleetKey* k = keys->FirstWithRole(security::KeyRole::kOperator);
    if (!k) {
      std::fprintf(stderr, "fleet-load: %s has no operator key to sign tasks\n", key_path.c_str());
      return 1;
    }
    key = *k;
  }
  const planning::Costmap costmap(map->grid);  // the server's default options
  std::mt19937_64 rng(seed);
  std::vector<geometry::Pose2> poses;
  for (const auto& p : FreePoints(costmap, options.robots, rng)) poses.emplace_back(p.x(), p.y(), 0.0);
  const auto targets = FreePoints(costmap, 200, rng);
  if (poses.empty() || targets.empty()) {
    std::fprintf(stderr, "fleet-load: %s has no free cell\n", map_path.c_str());
    return 1;
  }
  lcm::LCM lcm(url);
  if (!lcm.good()) {
    std::fprintf(stderr, "fleet-load: cannot open LCM (url '%s')\n", url.c_str());
    return 1;
  }
  auto& stop = bridge::InstallStopSignalHandlers();
  const int64_t start = bridge::WallUtime();
  tools::FleetLoad load(lcm, options, poses, targets, key, [] { return bridge::WallUtime(); }, start);
  const int64_t window_start = start + static_cast<int64_t>(warmup_s * 1e6);
  const int64_t window_end = window_start + static_cast<int64_t>(window_s * 1e6);
  const int self = static_cast<int>(getpid());
  tools::ServerFigures server;
  double cpu0 = 0, wait0 = 0;
  int64_t drops0 = 0, own_drops0 = 0;
  bool in_window = false;
  int64_t next_sample = window_start;
  while (!stop.load()) {
    while (lcm.handleTimeout(0) > 0) {
    }
    const int64_t now = bridge::WallUtime();
    if (!in_window && now >= window_start) {
      in_window = true;
      load.StartWindow(now);
      if (server_pid > 0) {
        auto c = tools::ReadCpuSeconds(server_pid);
        server.alive = c.ok();
        cpu0 = c ? *c : 0;
        if (auto w = tools::ReadRunDelaySeconds(server_pid)) wait0 = *w;
        drops0 = tools::ReadUdpStats(server_pid).drops;
      }
      own_drops0 = tools::ReadUdpStats(self).drops;
    }
    if (in_window && now >= next_sample && server_pid > 0) {
      server.rx_queue_max_kb = std::max(server.rx_queue_max_kb, tools::ReadUdpStats(server_pid).rx_queue_bytes / 1e3);
      next_sample += 100000;
    }
    if (now >= window_end) {
      load.EndWindow(now);
      break;
    }
    load.Tick(now);
    lcm.handleTimeout(1);
  }
  if (stop.load()) return 1;
  const tools::FleetLoadReport report = load.Report();
  if (server_pid > 0) {
    auto c = tools::ReadCpuSeconds(server_pid);
    server.alive = server.alive && c.ok();
    if (c) server.cpu_pct = 100.0 * (*c - cpu0) / report.window_s;
    if (auto w = tools::ReadRunDelaySeconds(server_pid)) server.wait_pct = 100.0 * (*w - wait0) / report.window_s;
    server.drops = tools::ReadUdpStats(server_pid).drops - drops0;
    if (auto m = tools::ReadMemoryMb(server_pid)) server.rss_mb = *m;
    if (auto m = tools::ReadMemoryMb(server_pid, "VmHWM")) server.rss_peak_mb = *m;
  }
  const tools::UdpSocketStats own = tools::ReadUdpStats(self);
  server.loadgen_drops = own.drops - own_drops0;
  std::fprintf(stderr, "fleet-load: %d robots, %lld statuses sent in %.1f s; own sockets %d, drops %lld\n",
               options.robots, static_cast<long long>(report.statuses_sent), report.window_s, own.sockets,
               static_cast<long long>(own.drops));
  const tools::Verdict verdict = tools::Judge(report, server, verdict_options);
  std::printf("%s\n", tools::FormatJson(report, server, verdict).c_str());
  return verdict.handled ? 0 : 3;
}
