#pragma once
// fleet-logstat's logic: per-channel counts, rates, gaps and decode failures of a recorded
// LCM log, fed one event at a time (no file access here; the executable reads the log).
#include <cstdint>
#include <map>
#include <string>
#include <vector>

namespace sonarfleet::tools {

struct LogStatsOptions {
  // An interval between two messages of a channel is a gap when it is longer than
  // gap_factor times the channel's median interval and longer than min_gap_s.
  double gap_factor = 5.0;
  double min_gap_s = 0.5;
};

struct ChannelStats {
  std::string channel;
  std::string type;  // expected type, "?" for a channel not in the channel table
  int64_t count = 0;
  int64_t bytes = 0;
  int64_t first_utime = 0;  // the times given to Add() (log or message clock), us
  int64_t last_utime = 0;
  double rate_hz = 0.0;  // (count - 1) / (last - first); 0 with fewer than 2 messages
  double median_interval_s = 0.0;
  double max_interval_s = 0.0;
  int64_t gaps = 0;  // intervals that count as gaps (LogStatsOptions)
  int64_t decode_failures = 0;
  std::string first_failure;  // why the first failing message did not decode
  int64_t out_of_order = 0;   // timestamps that went backwards
};

struct LogSummary {
  std::vector<ChannelStats> channels;  // sorted by channel name
  int64_t events = 0;
  int64_t decode_failures = 0;
  int64_t unknown_channels = 0;  // channels not in the table
  int64_t gaps = 0;
  double duration_s = 0.0;  // the longest first-to-last span of a channel (channels may differ in clock)
};

class LogStats {
 public:
  explicit LogStats(const LogStatsOptions& options) : options_(options) {}
  void Add(const std::string& channel, int64_t utime, const void* data, int size);
  LogSummary Summarize() const;

 private:
  struct Channel {
    std::string type;
    std::vector<int64_t> utimes;
    int64_t bytes = 0;
    int64_t decode_failures = 0;
    int64_t out_of_order = 0;
    std::string first_failure;
  };
  LogStatsOptions options_;
  std::map<std::string, Channel> channels_;
};

// A fixed-width table, one channel per line, then a totals line.
std::string FormatTable(const LogSummary& s);
// One JSON object on one line (no trailing newline).
std::string FormatJson(const LogSummary& s);

}  // namespace sonarfleet::tools
