#include "tools/logstat/log_stats.h"

#include <algorithm>
#include <cstdio>

#include "tools/logstat/channel_types.h"

namespace sonarfleet::tools {

void LogStats::Add(const std::string& channel, int64_t utime, const void* data, int size) {
  auto [it, inserted] = channels_.try_emplace(channel);
  Channel& c = it->second;
  if (inserted) c.type = channel == kLcmSelfTest ? "(lcm self test)" : ChannelType(channel).value_or("?");
  if (!c.utimes.empty() && utime < c.utimes.back()) ++c.out_of_order;
  c.utimes.push_back(utime);
  c.bytes += size;
  if (c.type == "?" || channel == kLcmSelfTest) return;
  const std::string problem = DecodeProblem(c.type, data, size);
  if (!problem.empty()) {
    if (c.decode_failures == 0) c.first_failure = problem;
    ++c.decode_failures;
  }
}

LogSummary LogStats::Summarize() const {
  LogSummary s;
  for (const auto& [name, c] : channels_) {
    ChannelStats cs;
    cs.channel = name;
    cs.type = c.type;
    cs.count = static_cast<int64_t>(c.utimes.size());
    cs.bytes = c.bytes;
    cs.decode_failures = c.decode_failures;
    cs.first_failure = c.first_failure;
    cs.out_of_order = c.out_of_order;
    std::vector<int64_t> t = c.utimes;
    std::sort(t.begin(), t.end());
    cs.first_utime = t.front();
    cs.last_utime = t.back();
    if (t.size() >= 2) {
      std::vector<double> intervals;
      intervals.reserve(t.size() - 1);
      for (size_t i = 1; i < t.size(); ++i) intervals.push_back((t[i] - t[i - 1]) * 1e-6);
      const double span_s = (t.back() - t.front()) * 1e-6;
      cs.rate_hz = span_s > 0 ? (t.size() - 1) / span_s : 0.0;
      std::vector<double> sorted = intervals;
      std::nth_element(sorted.begin(), sorted.begin() + sorted.size() / 2, sorted.end());
      cs.median_interval_s = sorted[sorted.size() / 2];
      cs.max_interval_s = *std::max_element(intervals.begin(), intervals.end());
      const double gap_s = std::max(options_.min_gap_s, options_.gap_factor * cs.median_interval_s);
      for (double d : intervals)
        if (d > gap_s) ++cs.gaps;
    }
    s.duration_s = std::max(s.duration_s, (cs.last_utime - cs.first_utime) * 1e-6);
    s.events += cs.count;
    s.decode_failures += cs.decode_failures;
    s.gaps += cs.gaps;
    if (cs.type == "?") ++s.unknown_channels;
    s.channels.push_back(std::move(cs));
  }
  return s;
}

std::string FormatTable(const LogSummary& s) {
  std::string out;
  char line[512];
  std::snprintf(line, sizeof line, "%-22s %-18s %8s %9s %10s %8s %5s %7s\n", "channel", "type", "count", "rate_hz",
                "max_gap_s", "kbytes", "gaps", "undecod");
  out += line;
  for (const auto& c : s.channels) {
    std::snprintf(line, sizeof line, "%-22s %-18s %8lld %9.2f %10.3f %8.1f %5lld %7lld\n", c.channel.c_str(),
                  c.type.c_str(), static_cast<long long>(c.count), c.rate_hz, c.max_interval_s, c.bytes / 1024.0,
                  static_cast<long long>(c.gaps), static_cast<long long>(c.decode_failures));
    out += line;
  }
  std::snprintf(line, sizeof line,
                "total: %lld events on %zu channels over %.2f s; gaps %lld; undecodable %lld; unknown channels %lld\n",
                static_cast<long long>(s.events), s.channels.size(), s.duration_s, static_cast<long long>(s.gaps),
                static_cast<long long>(s.decode_failures), static_cast<long long>(s.unknown_channels));
  out += line;
  for (const auto& c : s.channels) {
    if (c.decode_failures > 0) out += "undecodable on " + c.channel + ": " + c.first_failure + "\n";
    if (c.type == "?") out += "unknown channel " + c.channel + " (not in lcmtypes/README.md)\n";
    if (c.out_of_order > 0) out += "timestamps going backwards on " + c.channel + ": " + std::to_string(c.out_of_order) + "\n";
  }
  return out;
}

namespace {
std::string JsonString(const std::string& v) {
  std::string o = "\"";
  for (char ch : v) {
    if (ch == '"' || ch == '\\') o += '\\';
    if (static_cast<unsigned char>(ch) < 0x20) {
      char b[8];
      std::snprintf(b, sizeof b, "\\u%04x", ch);
      o += b;
      continue;
    }
    o += ch;
  }
  return o + "\"";
}
}  // namespace

std::string FormatJson(const LogSummary& s) {
  char buf[256];
  std::snprintf(buf, sizeof buf,
                "{\"events\": %lld, \"num_channels\": %zu, \"duration_s\": %.3f, \"gaps\": %lld, "
                "\"decode_failures\": %lld, \"unknown_channels\": %lld, \"channels\": {",
                static_cast<long long>(s.events), s.channels.size(), s.duration_s, static_cast<long long>(s.gaps),
                static_cast<long long>(s.decode_failures), static_cast<long long>(s.unknown_channels));
  std::string out = buf;
  bool first = true;
  for (const auto& c : s.channels) {
    std::snprintf(buf, sizeof buf,
                  ": {\"type\": \"%s\", \"count\": %lld, \"rate_hz\": %.3f, \"max_gap_s\": %.3f, \"gaps\": %lld, "
                  "\"decode_failures\": %lld}",
                  c.type.c_str(), static_cast<long long>(c.count), c.rate_hz, c.max_interval_s,
                  static_cast<long long>(c.gaps), static_cast<long long>(c.decode_failures));
    out += (first ? "" : ", ") + JsonString(c.channel) + buf;
    first = false;
  }
  return out + "}}";
}

}  // namespace sonarfleet::tools
