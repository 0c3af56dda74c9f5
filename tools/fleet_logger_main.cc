// fleet-logger --out PATH [--split-mb MB] [--channels REGEX | --exclude REGEX] [--duration S]
//              [--url URL] [--force]
// Records LCM traffic into an LCM log (the lcm-logger format), starting PATH.00, PATH.01, ...
// whenever the current file would pass --split-mb (without it: PATH alone). One thread
// receives and writes, so a switch between files loses no message. --channels keeps only
// channels matching REGEX, --exclude drops them (whole-name match). Stops on SIGINT/SIGTERM or
// after --duration seconds and prints one line per file: "fleet-logger: FILE: N events"
// (scripts/fleet-log runs it). Exit 0, 1 on a file error, 2 on bad flags.
#include <chrono>
#include <cstdio>
#include <lcm/lcm-cpp.hpp>
#include <map>
#include <regex>

#include "core/bridge/process_support.h"
#include "core/common/flags.h"
#include "tools/logger/rotating_log.h"

using namespace sonarfleet;

namespace {

class Recorder {
 public:
  Recorder(tools::RotatingLog& log, std::optional<std::regex> keep, std::optional<std::regex> drop)
      : log_(log), keep_(std::move(keep)), drop_(std::move(drop)) {}
  void OnMessage(const lcm::ReceiveBuffer* rbuf, const std::string& channel) {
    if (failed_) return;
    if (keep_ && !std::regex_match(channel, *keep_)) return;
    if (drop_ && std::regex_match(channel, *drop_)) return;
    const size_t before = log_.files().size();
    if (auto s = log_.Write(channel, rbuf->recv_utime, rbuf->data, static_cast<int32_t>(rbuf->data_size)); !s) {
      std::fprintf(stderr, "fleet-logger: %s\n", s.error().c_str());
      failed_ = true;
      return;
    }
    if (log_.files().size() != before) per_file_.push_back(0);
    ++per_file_.back();
  }
  bool failed() const { return failed_; }
  const std::vector<int64_t>& per_file() const { return per_file_; }

 private:
  tools::RotatingLog& log_;
  std::optional<std::regex> keep_, drop_;
  bool failed_ = false;
  std::vector<int64_t> per_file_{0};
};

std::optional<std::regex> Compile(const std::string& flag, const std::string& pattern, bool* ok) {
  if (pattern.empty()) return std::nullopt;
  try {
    return std::regex(pattern, std::regex::extended);
  } catch (const std::regex_error& e) {
    std::fprintf(stderr, "fleet-logger: --%s '%s': %s\n", flag.c_str(), pattern.c_str(), e.what());
    *ok = false;
    return std::nullopt;
  }
}

}  // namespace

int main(int argc, char** argv) {
  Flags flags(argc, argv, {"help", "force"});
  if (flags.Has("help")) {
    std::printf("usage: fleet-logger --out PATH [--split-mb MB] [--channels REGEX | --exclude REGEX] [--duration S]\n"
                "                    [--url URL] [--force]\n");
    return 0;
  }
  const std::string out = flags.String("out", "");
  const double split_mb = flags.Double("split-mb", 0.0);
  const std::string channels = flags.String("channels", "");
  const std::string exclude = flags.String("exclude", "");
  const double duration_s = flags.Double("duration", 0.0);
  const std::string url = flags.String("url", "");
  const bool force = flags.Bool("force");
  if (const std::string e = flags.Errors(); !e.empty()) {
    std::fprintf(stderr, "fleet-logger: %s\n", e.c_str());
    return 2;
  }
  if (out.empty() || !(split_mb >= 0) || !(duration_s >= 0) || (!channels.empty() && !exclude.empty())) {
    std::fprintf(stderr, "fleet-logger: need --out, --split-mb >= 0, --duration >= 0, not both --channels and --exclude\n");
    return 2;
  }
  bool ok = true;
  auto keep = Compile("channels", channels, &ok);
  auto drop = Compile("exclude", exclude, &ok);
  if (!ok) return 2;
  tools::RotatingLogOptions options;
  options.path = out;
  options.split_bytes = static_cast<int64_t>(split_mb * 1e6);
  options.overwrite = force;
  auto log = tools::RotatingLog::Open(options);
  if (!log) {
    std::fprintf(stderr, "fleet-logger: %s\n", log.error().c_str());
    return 1;
  }
  lcm::LCM lcm(url);
  if (!lcm.good()) {
    std::fprintf(stderr, "fleet-logger: cannot open LCM (url '%s')\n", url.c_str());
    return 1;
  }
  auto& stop = bridge::InstallStopSignalHandlers();
  Recorder recorder(**log, std::move(keep), std::move(drop));
  // Unbounded queue: LCM's default (30 messages) drops bursts while the disk is slow.
  lcm.subscribe(".*", &Recorder::OnMessage, &recorder)->setQueueCapacity(0);
  const auto start = std::chrono::steady_clock::now();
  auto next_flush = start;
  while (!stop.load() && !recorder.failed()) {
    lcm.handleTimeout(50);
    const auto now = std::chrono::steady_clock::now();
    if (duration_s > 0 && now - start >= std::chrono::duration<double>(duration_s)) break;
    if (now >= next_flush) {
      (*log)->Flush();  // at most 0.1 s of messages unwritten if the process is killed
      next_flush = now + std::chrono::milliseconds(100);
    }
  }
  while (lcm.handleTimeout(0) > 0 && !recorder.failed()) {
  }
  (*log)->Close();
  const auto& files = (*log)->files();
  for (size_t i = 0; i < files.size(); ++i)
    std::printf("fleet-logger: %s: %lld events\n", files[i].c_str(),
                static_cast<long long>(i < recorder.per_file().size() ? recorder.per_file()[i] : 0));
  return recorder.failed() ? 1 : 0;
}
