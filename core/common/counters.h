#pragma once
// Named event counters (rejected inputs by reason, ...), reported in status messages.
#include <cstdint>
#include <map>
#include <string>

namespace sonarfleet {

class Counters {
 public:
  void Increment(const std::string& name, int64_t by = 1) { counts_[name] += by; }
  int64_t Get(const std::string& name) const {
    auto it = counts_.find(name);
    return it == counts_.end() ? 0 : it->second;
  }
  int64_t Total() const {
    int64_t t = 0;
    for (const auto& kv : counts_) t += kv.second;
    return t;
  }
  const std::map<std::string, int64_t>& all() const { return counts_; }
  // "name=value name=value", sorted by name; "none" when empty.
  std::string ToString() const {
    if (counts_.empty()) return "none";
    std::string s;
    for (const auto& kv : counts_) s += (s.empty() ? "" : " ") + kv.first + "=" + std::to_string(kv.second);
    return s;
  }

 private:
  std::map<std::string, int64_t> counts_;
};

}  // namespace sonarfleet
