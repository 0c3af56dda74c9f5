#include "tools/load/verdict.h"

#include <cmath>
#include <sstream>

namespace sonarfleet::tools {

Verdict Judge(const FleetLoadReport& load, const ServerFigures& server, const VerdictOptions& o) {
  Verdict v;
  auto fail = [&](bool bad, const char* why) {
    if (bad) v.reasons.push_back(why);
  };
  fail(!server.alive, "server_exited");
  fail(server.drops > 0, "server_drops");
  fail(server.rx_queue_max_kb > o.max_rx_queue_kb, "server_backlog");
  // One directive less than the rate gives is the window's phase, not the server.
  fail(load.robots_without_directive > 0 ||
           load.directive_hz_min * load.window_s + 1 < o.min_directive_fraction * o.directive_hz * load.window_s,
       "directive_rate");
  fail(load.directive_gap_max_s > o.max_directive_gap_s, "directive_gap");
  fail(server.cpu_pct > o.max_cpu_pct, "server_cpu");
  fail(load.tasks_unfinished > 0, "tasks_unfinished");
  fail(load.done_latency.count > 0 && load.done_latency.p99_s > o.max_done_latency_s, "task_done_latency");
  fail(load.tasks_sent > 0 && load.tasks_done == 0, "no_task_done");
  fail(load.statuses_sent < 0.99 * load.status_expected, "loadgen_behind");
  fail(server.loadgen_drops > 0, "loadgen_drops");
  v.handled = v.reasons.empty();
  return v;
}

std::string FormatJson(const FleetLoadReport& l, const ServerFigures& s, const Verdict& v) {
  std::ostringstream o;
  o.precision(4);
  auto num = [&](const char* key, double x) {
    o << ", \"" << key << "\": ";
    if (!std::isfinite(x)) {
      o << "null";
    } else if (x == std::floor(x) && std::fabs(x) < 1e15) {
      o << static_cast<long long>(x);  // counts stay exact
    } else {
      o << x;
    }
  };
  o << "{\"robots\": " << l.robots << ", \"handled\": " << (v.handled ? "true" : "false") << ", \"reasons\": [";
  for (size_t i = 0; i < v.reasons.size(); ++i) o << (i ? ", " : "") << '"' << v.reasons[i] << '"';
  o << "]";
  num("window_s", l.window_s);
  num("cpu_pct", s.cpu_pct);
  num("server_wait_pct", s.wait_pct);
  num("rss_mb", s.rss_mb);
  num("rss_peak_mb", s.rss_peak_mb);
  num("status_hz_sent", l.window_s > 0 ? l.statuses_sent / l.window_s : 0);
  num("statuses_sent", static_cast<double>(l.statuses_sent));
  num("status_expected", l.status_expected);
  num("statuses_sent_total", static_cast<double>(l.statuses_sent_total));
  num("publish_errors", static_cast<double>(l.publish_errors));
  num("heartbeats_sent", static_cast<double>(l.heartbeats_sent));
  num("server_drops", static_cast<double>(s.drops));
  num("server_rx_queue_max_kb", s.rx_queue_max_kb);
  num("loadgen_drops", static_cast<double>(s.loadgen_drops));
  num("directives", static_cast<double>(l.directives));
  num("directive_hz_min", l.directive_hz_min);
  num("directive_hz_mean", l.directive_hz_mean);
  num("directive_gap_max_s", l.directive_gap_max_s);
  num("directive_age_p99_s", l.directive_age.p99_s);
  num("tasks_sent", static_cast<double>(l.tasks_sent));
  num("tasks_done", l.tasks_done);
  num("tasks_unfinished", l.tasks_unfinished);
  num("assign_latency_p50_s", l.assign_latency.p50_s);
  num("assign_latency_max_s", l.assign_latency.max_s);
  num("done_latency_p99_s", l.done_latency.p99_s);
  o << "}";
  return o.str();
}

}  // namespace sonarfleet::tools
