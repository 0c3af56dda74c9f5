#include "core/security/replay_guard.h"

#include <cmath>

namespace sonarfleet::security {

const char* AuthVerdictCounter(AuthVerdict v) {
  switch (v) {
    case AuthVerdict::kOk: return "ok";
    case AuthVerdict::kUnsigned: return "bad_signature";
    case AuthVerdict::kUnknownKey: return "unknown_key";
    case AuthVerdict::kWrongRole: return "wrong_key_role";
    case AuthVerdict::kBadSignature: return "bad_signature";
    case AuthVerdict::kReplayed: return "replayed";
    case AuthVerdict::kStale: return "stale";
  }
  return "?";
}

AuthVerdict ReplayGuard::Check(int32_t key_id, const std::string& channel, int64_t seq, int64_t signed_utime,
                               int64_t now_utime) const {
  if (std::abs(static_cast<double>(now_utime - signed_utime)) * 1e-6 > options_.max_clock_difference_s)
    return AuthVerdict::kStale;
  auto it = highest_seq_.find({key_id, channel});
  if (it != highest_seq_.end() && seq <= it->second) return AuthVerdict::kReplayed;
  return AuthVerdict::kOk;
}

void ReplayGuard::Accept(int32_t key_id, const std::string& channel, int64_t seq) {
  int64_t& highest = highest_seq_[{key_id, channel}];
  if (seq > highest) highest = seq;
}

}  // namespace sonarfleet::security
