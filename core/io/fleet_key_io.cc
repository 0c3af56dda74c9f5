#include "core/io/fleet_key_io.h"

#include <sys/stat.h>

#include <cstdio>
#include <fstream>

#include "core/io/yaml_reader.h"

namespace sonarfleet::io {
namespace {

std::string Hex(const std::vector<uint8_t>& bytes) {
  static const char* kDigits = "0123456789abcdef";
  std::string s;
  for (uint8_t b : bytes) {
    s += kDigits[b >> 4];
    s += kDigits[b & 15];
  }
  return s;
}

void ReadKeys(const YAML::Node& root, security::Keyring* ring, YamlErrors* errors) {
  YamlMap m(root, "", errors);
  if (!m.valid()) return;
  int version = 0;
  if (m.Required("format_version", &version) && version != kFleetKeyFormatVersion)
    errors->Add("format_version", "unsupported version " + std::to_string(version));
  const YAML::Node keys = m.Child("keys");
  if (!keys.IsSequence() || keys.size() == 0) {
    errors->Add("keys", "expected a non-empty list of keys");
    return;
  }
  for (size_t i = 0; i < keys.size(); ++i) {
    const std::string path = "keys[" + std::to_string(i) + "]";
    YamlMap k(keys[i], path, errors);
    security::FleetKey key;
    std::string role, hex;
    if (!k.Required("id", &key.id) | !k.Required("role", &role) | !k.Required("secret_hex", &hex)) continue;
    auto r = security::ParseKeyRole(role);
    if (!r) {
      errors->Add(k.PathOf("role"), r.error());
      continue;
    }
    key.role = *r;
    auto secret = security::ParseHexSecret(hex);
    if (!secret) {
      errors->Add(k.PathOf("secret_hex"), secret.error());
      continue;
    }
    key.secret = std::move(*secret);
    if (auto s = ring->Add(std::move(key)); !s) errors->Add(k.PathOf("id"), s.error());
  }
}

}  // namespace

Result<security::Keyring> LoadKeyring(const std::string& path) {
  using R = Result<security::Keyring>;
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) return R::Failure(path + ": cannot open");
  if (st.st_mode & 077) {
    char mode[8];
    std::snprintf(mode, sizeof(mode), "%03o", static_cast<unsigned>(st.st_mode & 0777));
    return R::Failure(path + ": group or others may read it (mode " + mode + "); run chmod 600 on it");
  }
  auto root = LoadYamlFile(path);
  if (!root) return R::Failure(root.error());
  YamlErrors errors(path);
  security::Keyring ring;
  ReadKeys(*root, &ring, &errors);
  if (!errors.empty()) return R::Failure(errors.ToString());
  return ring;
}

Status SaveKeyring(const security::Keyring& ring, const std::string& path) {
  std::string text = "# sonarfleet fleet keys: keep secret (mode 600)\nformat_version: 1\nkeys:\n";
  for (const auto& [id, k] : ring.keys()) {
    text += "  - {id: " + std::to_string(id) + ", role: " + security::KeyRoleName(k.role) + ", secret_hex: \"" +
            Hex(k.secret) + "\"}\n";
  }
  const std::string tmp = path + ".tmp";
  {
    std::ofstream out(tmp, std::ios::trunc);
    if (!out) return Status::Failure(tmp + ": cannot write");
    ::chmod(tmp.c_str(), 0600);
    out << text;
    if (!out.flush()) return Status::Failure(tmp + ": write failed");
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) return Status::Failure(path + ": cannot replace");
  return OkStatus();
}

}  // namespace sonarfleet::io
