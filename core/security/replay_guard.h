#pragma once
// Freshness and replay rules for signed messages (lcmtypes/README.md): a seq not greater
// than the highest accepted for the same (key id, channel) is a replay; a signing time
// further than the tolerance from the receiver's clock is stale. Pure: the receiver's
// clock comes in as an argument (sim time under the simulator).
#include <cstdint>
#include <map>
#include <string>
#include <utility>

namespace sonarfleet::security {

enum class AuthVerdict {
  kOk,
  kUnsigned,      // key id 0 on a channel that needs a signature
  kUnknownKey,    // key id not in the receiver's keyring
  kWrongRole,     // a known key, but not one allowed to sign this message
  kBadSignature,  // the HMAC does not match
  kReplayed,      // seq not above the last accepted one
  kStale,         // signing time outside the tolerance
};

// The status counter a rejection is counted under ("bad_signature", "replayed", ...).
// Unsigned messages count as "bad_signature" (lcmtypes/README.md).
const char* AuthVerdictCounter(AuthVerdict verdict);

struct ReplayGuardOptions {
  double max_clock_difference_s = 30.0;
};

class ReplayGuard {
 public:
  explicit ReplayGuard(const ReplayGuardOptions& options = {}) : options_(options) {}
  // kOk, kReplayed or kStale; does not remember anything.
  AuthVerdict Check(int32_t key_id, const std::string& channel, int64_t seq, int64_t signed_utime,
                    int64_t now_utime) const;
  // Records an accepted message (call after every other check passed).
  void Accept(int32_t key_id, const std::string& channel, int64_t seq);

 private:
  ReplayGuardOptions options_;
  std::map<std::pair<int32_t, std::string>, int64_t> highest_seq_;
};

}  // namespace sonarfleet::security
