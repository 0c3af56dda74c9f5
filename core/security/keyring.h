#pragma once
// The fleet's shared secrets (lcmtypes/README.md, "Authentication envelope"). Each key
// has an id (carried in auth_t.key_id) and a role: who may sign with it. A receiver
// checks the role as well as the signature, so an operator's key cannot sign a directive
// that only the fleet server may send.
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "core/common/result.h"

namespace sonarfleet::security {

enum class KeyRole { kServer, kOperator, kRig, kRobot };

const char* KeyRoleName(KeyRole role);
// "server", "operator", "rig", "robot".
Result<KeyRole> ParseKeyRole(const std::string& name);

struct FleetKey {
  int32_t id = 0;  // > 0 (0 is auth_t::KEY_UNSIGNED)
  KeyRole role = KeyRole::kServer;
  std::vector<uint8_t> secret;  // at least kMinSecretBytes
};

inline constexpr size_t kMinSecretBytes = 16;

// Lower- or upper-case hex, an even number of digits, at least kMinSecretBytes bytes.
Result<std::vector<uint8_t>> ParseHexSecret(const std::string& hex);

// A new secret from OpenSSL's CSPRNG.
std::vector<uint8_t> RandomSecret(size_t bytes = 32);

class Keyring {
 public:
  // Fails on an id <= 0, a duplicate id or a short secret.
  Status Add(FleetKey key);
  const FleetKey* Find(int32_t id) const;
  // The first key with this role, or nullptr (what a signer uses).
  const FleetKey* FirstWithRole(KeyRole role) const;
  bool empty() const { return keys_.empty(); }
  size_t size() const { return keys_.size(); }
  const std::map<int32_t, FleetKey>& keys() const { return keys_; }

 private:
  std::map<int32_t, FleetKey> keys_;
};

}  // namespace sonarfleet::security
