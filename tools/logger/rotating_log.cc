#include "tools/logger/rotating_log.h"

#include <sys/stat.h>

#include <cstdio>
#include <lcm/lcm-cpp.hpp>

namespace sonarfleet::tools {
namespace {

bool Exists(const std::string& path) {
  struct stat st;
  return stat(path.c_str(), &st) == 0;
}

// An event's size in the file: sync word, event number, timestamp, channel and data
// lengths (4 + 8 + 8 + 4 + 4 bytes), then channel and data (lcm eventlog format).
int64_t EventBytes(const std::string& channel, int32_t size) { return 28 + static_cast<int64_t>(channel.size()) + size; }

}  // namespace

std::string SplitFileName(const std::string& path, int index) {
  char suffix[16];
  std::snprintf(suffix, sizeof(suffix), ".%02d", index);
  return path + suffix;
}

Result<std::unique_ptr<RotatingLog>> RotatingLog::Open(const RotatingLogOptions& options) {
  using R = Result<std::unique_ptr<RotatingLog>>;
  if (options.path.empty()) return R::Failure("no log file name");
  if (options.split_bytes < 0) return R::Failure(options.path + ": negative split size");
  std::unique_ptr<RotatingLog> log(new RotatingLog(options));
  if (auto s = log->OpenNext(); !s) return R::Failure(s.error());
  return log;
}

RotatingLog::~RotatingLog() { Close(); }

Status RotatingLog::OpenNext() {
  Close();
  const int index = static_cast<int>(files_.size());
  const std::string name = options_.split_bytes > 0 ? SplitFileName(options_.path, index) : options_.path;
  if (index >= 100000) return Status::Failure(name + ": too many split files");
  if (!options_.overwrite && Exists(name)) return Status::Failure(name + ": exists already");
  auto f = std::make_unique<lcm::LogFile>(name, "w");
  if (!f->good()) return Status::Failure(name + ": cannot create");
  file_ = std::move(f);
  files_.push_back(name);
  bytes_in_file_ = events_in_file_ = 0;
  return OkStatus();
}

Status RotatingLog::Write(const std::string& channel, int64_t utime, const void* data, int32_t size) {
  if (!file_) return Status::Failure(options_.path + ": closed");
  const int64_t n = EventBytes(channel, size);
  // Start the next file before an event that would take this one past the limit (a file
  // never exceeds split_bytes unless one event alone does).
  if (options_.split_bytes > 0 && events_in_file_ > 0 && bytes_in_file_ + n > options_.split_bytes) {
    if (auto s = OpenNext(); !s) return s;
  }
  lcm::LogEvent e;
  e.eventnum = events_in_file_;
  e.timestamp = utime;
  e.channel = channel;
  e.datalen = size;
  e.data = const_cast<void*>(data);
  if (file_->writeEvent(&e) != 0) return Status::Failure(files_.back() + ": write failed");
  bytes_in_file_ += n;
  bytes_total_ += n;
  ++events_in_file_;
  ++events_;
  return OkStatus();
}

void RotatingLog::Flush() {
  if (file_) std::fflush(file_->getFilePtr());
}

void RotatingLog::Close() {
  if (!file_) return;
  Flush();
  file_.reset();  // lcm::LogFile closes in its destructor
}

}  // namespace sonarfleet::tools
