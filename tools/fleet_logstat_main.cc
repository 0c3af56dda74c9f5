// fleet-logstat LOG [--json] [--clock log|msg] [--gap-factor X] [--min-gap-s S]
// A quick health check of a recorded LCM log: per channel its type, count, rate, longest
// interval, gaps and messages that do not decode. --clock log (default) times messages by
// lcm-logger's receive clock; --clock msg by their own utime (simulated time in a
// simulator run, so rates read as in the channel table even at --speed 10); HEARTBEAT keeps
// the log clock there, because its publishers stamp it on different clocks (wall, sim).
// Exit 0 if every message on a known channel decodes, 3 if some do not, 1 if the log is
// empty or cannot be read to its end, 2 on bad flags.
#include <cstdio>
#include <lcm/lcm-cpp.hpp>
#include <sys/stat.h>

#include "core/bridge/channels.h"
#include "core/common/flags.h"
#include "tools/logstat/channel_types.h"
#include "tools/logstat/log_stats.h"

using namespace sonarfleet;

int main(int argc, char** argv) {
  Flags flags(argc, argv, {"help", "json"});
  if (flags.Has("help") || flags.positional().size() != 1) {
    std::fprintf(stderr, "usage: fleet-logstat LOG [--json] [--clock log|msg] [--gap-factor X] [--min-gap-s S]\n");
    return flags.Has("help") ? 0 : 2;
  }
  const std::string path = flags.positional()[0];
  tools::LogStatsOptions options;
  options.gap_factor = flags.Double("gap-factor", options.gap_factor);
  options.min_gap_s = flags.Double("min-gap-s", options.min_gap_s);
  const bool json = flags.Bool("json");
  const std::string clock = flags.String("clock", "log");
  if (const std::string e = flags.Errors(); !e.empty()) {
    std::fprintf(stderr, "fleet-logstat: %s\n", e.c_str());
    return 2;
  }
  if (clock != "log" && clock != "msg") {
    std::fprintf(stderr, "fleet-logstat: --clock must be 'log' or 'msg', not '%s'\n", clock.c_str());
    return 2;
  }
  if (!(options.gap_factor > 0) || !(options.min_gap_s >= 0)) {
    std::fprintf(stderr, "fleet-logstat: --gap-factor must be > 0 and --min-gap-s >= 0\n");
    return 2;
  }
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) {
    std::fprintf(stderr, "fleet-logstat: %s: no such file\n", path.c_str());
    return 1;
  }
  lcm::LogFile log(path, "r");
  if (!log.good()) {
    std::fprintf(stderr, "fleet-logstat: %s: cannot open as an LCM log\n", path.c_str());
    return 1;
  }
  tools::LogStats stats(options);
  // readNextEvent() returns null at the end and on a broken event alike: where the last good
  // event ended says which.
  long good_end = 0;
  int64_t no_utime = 0;
  while (const lcm::LogEvent* ev = log.readNextEvent()) {
    good_end = std::ftell(log.getFilePtr());
    int64_t t = ev->timestamp;
    if (clock == "msg" && ev->channel != tools::kLcmSelfTest && ev->channel != bridge::channels::kHeartbeat) {
      if (auto u = tools::MessageUtime(ev->data, ev->datalen)) {
        t = *u;
      } else {
        ++no_utime;
      }
    }
    stats.Add(ev->channel, t, ev->data, ev->datalen);
  }
  const long stopped_at = good_end;
  const tools::LogSummary summary = stats.Summarize();
  if (json) {
    std::printf("%s\n", tools::FormatJson(summary).c_str());
  } else {
    std::fputs(tools::FormatTable(summary).c_str(), stdout);
  }
  if (stopped_at >= 0 && stopped_at < st.st_size) {
    std::fprintf(stderr, "fleet-logstat: %s: unreadable after event %lld (byte %ld of %lld): truncated or corrupt\n",
                 path.c_str(), static_cast<long long>(summary.events), stopped_at, static_cast<long long>(st.st_size));
    return 1;
  }
  if (no_utime > 0)
    std::fprintf(stderr, "fleet-logstat: %lld messages too short for a utime (timed by the log clock)\n",
                 static_cast<long long>(no_utime));
  if (summary.events == 0) {
    std::fprintf(stderr, "fleet-logstat: %s: no events\n", path.c_str());
    return 1;
  }
  return summary.decode_failures > 0 ? 3 : 0;
}
