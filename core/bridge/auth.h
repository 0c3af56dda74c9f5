#pragma once
// Signing and verifying the auth_t envelope of LCM messages (lcmtypes/README.md):
// hmac = HMAC-SHA256(secret, encode(message with the 32 hmac bytes zeroed)). LCM's
// encoding is canonical, so re-encoding a decoded message reproduces the signed bytes.
#include <cstring>
#include <string>
#include <vector>

#include "core/security/hmac_sha256.h"
#include "core/security/keyring.h"
#include "core/security/replay_guard.h"

namespace sonarfleet::bridge {

namespace internal {
template <typename Msg>
security::Digest DigestOf(Msg copy, const std::vector<uint8_t>& secret) {
  std::memset(copy.auth.hmac, 0, sizeof(copy.auth.hmac));
  std::vector<uint8_t> buffer(copy.getEncodedSize());
  copy.encode(buffer.data(), 0, static_cast<int>(buffer.size()));
  return security::HmacSha256(secret, buffer.data(), buffer.size());
}
}  // namespace internal

// Fills msg->auth (key id, seq, signing time) and its HMAC. Sign last: any field changed
// afterwards invalidates the signature.
template <typename Msg>
void Sign(Msg* msg, const security::FleetKey& key, int64_t seq, int64_t utime) {
  msg->auth.key_id = key.id;
  msg->auth.seq = seq;
  msg->auth.utime = utime;
  const security::Digest d = internal::DigestOf(*msg, key.secret);
  std::memcpy(msg->auth.hmac, d.data(), d.size());
}

// Checks the signature only: who signed (the key's role must be `role`) and that the
// bytes are as signed. Replay and freshness are the Verifier's job.
template <typename Msg>
security::AuthVerdict CheckSignature(const Msg& msg, const security::Keyring& keys, security::KeyRole role) {
  if (msg.auth.key_id == 0) return security::AuthVerdict::kUnsigned;
  const security::FleetKey* key = keys.Find(msg.auth.key_id);
  if (key == nullptr) return security::AuthVerdict::kUnknownKey;
  if (key->role != role) return security::AuthVerdict::kWrongRole;
  const security::Digest d = internal::DigestOf(msg, key->secret);
  return security::DigestsEqual(d.data(), msg.auth.hmac) ? security::AuthVerdict::kOk
                                                         : security::AuthVerdict::kBadSignature;
}

// Signs with one key and a strictly increasing seq, started from the signer's clock in
// microseconds so a restarted signer stays above what receivers have seen.
class Signer {
 public:
  Signer(security::FleetKey key, int64_t start_seq) : key_(std::move(key)), seq_(start_seq) {}
  template <typename Msg>
  void Sign(Msg* msg, int64_t utime) {
    bridge::Sign(msg, key_, ++seq_, utime);
  }
  const security::FleetKey& key() const { return key_; }

 private:
  security::FleetKey key_;
  int64_t seq_;
};

// The receiving side: signature, role, then replay and freshness per channel.
class Verifier {
 public:
  Verifier(security::Keyring keys, const security::ReplayGuardOptions& options = {})
      : keys_(std::move(keys)), guard_(options) {}
  template <typename Msg>
  security::AuthVerdict Verify(const Msg& msg, const std::string& channel, security::KeyRole role,
                               int64_t now_utime) {
    const security::AuthVerdict v = CheckSignature(msg, keys_, role);
    if (v != security::AuthVerdict::kOk) return v;
    const security::AuthVerdict fresh = guard_.Check(msg.auth.key_id, channel, msg.auth.seq, msg.auth.utime, now_utime);
    if (fresh == security::AuthVerdict::kOk) guard_.Accept(msg.auth.key_id, channel, msg.auth.seq);
    return fresh;
  }
  const security::Keyring& keys() const { return keys_; }

 private:
  security::Keyring keys_;
  security::ReplayGuard guard_;
};

}  // namespace sonarfleet::bridge
