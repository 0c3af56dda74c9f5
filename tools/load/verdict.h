#pragma once
// When fleet-server "handles" N robots (docs/server-scale.md). Over the measurement window:
//  1. the kernel dropped none of the datagrams sent to the server's socket (no STATUS lost
//     before the server read it) and its receive queue never held more than max_rx_queue_kb
//     (no backlog building up);
//  2. every robot got its DIRECTIVE at >= min_directive_fraction of the nominal rate and
//     never waited longer than max_directive_gap_s for one;
//  3. the server used at most max_cpu_pct of its one core (headroom, not saturation);
//  4. every task old enough to be done was done, with the server noticing a robot's arrival
//     within max_done_latency_s (p99);
//  5. the load generator itself kept up (sent >= 99 % of the statuses due, dropped nothing),
//     else the run proves nothing and counts as not handled.
#include <string>
#include <vector>

#include "tools/load/fleet_load.h"

namespace sonarfleet::tools {

struct ServerFigures {
  bool alive = true;
  double cpu_pct = 0;  // of one core over the window
  double wait_pct = 0;  // runnable but not running (other processes on its core), % of the window
  double rss_mb = 0, rss_peak_mb = 0;
  int64_t drops = 0;             // kernel drops on the server's sockets in the window
  double rx_queue_max_kb = 0;    // largest receive queue sampled in the window
  int64_t loadgen_drops = 0;     // the same for fleet-load's own socket
};

struct VerdictOptions {
  double directive_hz = 2.0;  // the server's nominal directive rate (FleetServerOptions: 0.5 s)
  double min_directive_fraction = 0.9;
  double max_directive_gap_s = 1.0;
  double max_cpu_pct = 90.0;
  double max_rx_queue_kb = 1024.0;
  double max_done_latency_s = 1.0;
};

struct Verdict {
  bool handled = false;
  std::vector<std::string> reasons;  // why not, e.g. "server_drops", "directive_rate"
};

Verdict Judge(const FleetLoadReport& load, const ServerFigures& server, const VerdictOptions& options);

// One JSON object with the report, the server's figures and the verdict.
std::string FormatJson(const FleetLoadReport& load, const ServerFigures& server, const Verdict& verdict);

}  // namespace sonarfleet::tools
