#pragma once
// The fleet key file: the shared secrets of core/security/keyring.h, one per signer role.
//   # sonarfleet fleet keys: keep secret (mode 600)
//   format_version: 1
//   keys:
//     - {id: 1, role: server, secret_hex: "<at least 32 hex digits>"}
//     - {id: 2, role: operator, secret_hex: "..."}
// Like ssh with its private keys, a file that group or others may read is refused.
#include <string>

#include "core/common/result.h"
#include "core/security/keyring.h"

namespace sonarfleet::io {

inline constexpr int kFleetKeyFormatVersion = 1;

// Errors name the file and the key: "<file>: keys[1].secret_hex: ...".
Result<security::Keyring> LoadKeyring(const std::string& path);

// Writes the keyring with mode 600 (replacing the file).
Status SaveKeyring(const security::Keyring& keyring, const std::string& path);

}  // namespace sonarfleet::io
