#pragma once
// An LCM log (lcm::LogFile, the format lcm-logger writes) that starts a new file when the
// current one exceeds split_bytes: PATH.00, PATH.01, ... (or PATH alone without splitting).
// One writer, one thread: the switch happens between two events, so rotation loses none
// (Debian's lcm-logger 1.4 accepts --split-mb but never splits, docs/dashboard.md).
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "core/common/result.h"

namespace lcm {
class LogFile;
}

namespace sonarfleet::tools {

struct RotatingLogOptions {
  std::string path;          // file, or the base of PATH.NN with splitting
  int64_t split_bytes = 0;   // 0: one file; else the next file starts once this is exceeded
  bool overwrite = false;    // refuse existing files unless set
};

class RotatingLog {
 public:
  // Fails (naming the file) when a file exists (without overwrite) or cannot be created.
  static Result<std::unique_ptr<RotatingLog>> Open(const RotatingLogOptions& options);
  ~RotatingLog();

  // Appends one event (receive time in us). A failure names the file; the log stays usable
  // for the next file only if the failure was at a switch.
  Status Write(const std::string& channel, int64_t utime, const void* data, int32_t size);
  // Pushes buffered events to the kernel (a killed process then loses at most the unflushed).
  void Flush();
  // Closes the current file (also done by the destructor).
  void Close();

  const std::vector<std::string>& files() const { return files_; }  // in order, the last one current
  int64_t events() const { return events_; }                        // over all files
  int64_t bytes() const { return bytes_total_; }

 private:
  explicit RotatingLog(const RotatingLogOptions& options) : options_(options) {}
  Status OpenNext();

  RotatingLogOptions options_;
  std::unique_ptr<lcm::LogFile> file_;
  std::vector<std::string> files_;
  int64_t bytes_in_file_ = 0, bytes_total_ = 0, events_ = 0, events_in_file_ = 0;
};

// PATH.NN, the name of file `index` of a split log.
std::string SplitFileName(const std::string& path, int index);

}  // namespace sonarfleet::tools
