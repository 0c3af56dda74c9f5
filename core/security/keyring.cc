#include "core/security/keyring.h"

#include <openssl/rand.h>

#include <stdexcept>

namespace sonarfleet::security {

const char* KeyRoleName(KeyRole role) {
  switch (role) {
    case KeyRole::kServer: return "server";
    case KeyRole::kOperator: return "operator";
    case KeyRole::kRig: return "rig";
    case KeyRole::kRobot: return "robot";
  }
  return "?";
}

Result<KeyRole> ParseKeyRole(const std::string& name) {
  for (KeyRole r : {KeyRole::kServer, KeyRole::kOperator, KeyRole::kRig, KeyRole::kRobot})
    if (name == KeyRoleName(r)) return r;
  return Result<KeyRole>::Failure("unknown key role '" + name + "' (server, operator, rig, robot)");
}

Result<std::vector<uint8_t>> ParseHexSecret(const std::string& hex) {
  using R = Result<std::vector<uint8_t>>;
  if (hex.size() % 2 != 0) return R::Failure("hex secret has an odd number of digits");
  auto digit = [](char c) -> int {
    if (c >= '0' && c <= '9') return c - '0';
    if (c >= 'a' && c <= 'f') return c - 'a' + 10;
    if (c >= 'A' && c <= 'F') return c - 'A' + 10;
    return -1;
  };
  std::vector<uint8_t> out;
  out.reserve(hex.size() / 2);
  for (size_t i = 0; i < hex.size(); i += 2) {
    const int hi = digit(hex[i]), lo = digit(hex[i + 1]);
    if (hi < 0 || lo < 0) return R::Failure("hex secret has a non-hex character at position " + std::to_string(hi < 0 ? i : i + 1));
    out.push_back(static_cast<uint8_t>(hi * 16 + lo));
  }
  if (out.size() < kMinSecretBytes)
    return R::Failure("secret too short: " + std::to_string(out.size()) + " bytes, need at least " +
                      std::to_string(kMinSecretBytes));
  return out;
}

std::vector<uint8_t> RandomSecret(size_t bytes) {
  std::vector<uint8_t> out(bytes);
  if (RAND_bytes(out.data(), static_cast<int>(out.size())) != 1) throw std::runtime_error("RAND_bytes failed");
  return out;
}

Status Keyring::Add(FleetKey key) {
  if (key.id <= 0) return Status::Failure("key id must be > 0 (0 means unsigned), got " + std::to_string(key.id));
  if (key.secret.size() < kMinSecretBytes) return Status::Failure("key " + std::to_string(key.id) + ": secret too short");
  if (keys_.count(key.id)) return Status::Failure("duplicate key id " + std::to_string(key.id));
  keys_.emplace(key.id, std::move(key));
  return OkStatus();
}

const FleetKey* Keyring::Find(int32_t id) const {
  auto it = keys_.find(id);
  return it == keys_.end() ? nullptr : &it->second;
}

const FleetKey* Keyring::FirstWithRole(KeyRole role) const {
  for (const auto& [id, key] : keys_)
    if (key.role == role) return &key;
  return nullptr;
}

}  // namespace sonarfleet::security
