#include "core/security/hmac_sha256.h"

#include <openssl/crypto.h>
#include <openssl/evp.h>
#include <openssl/hmac.h>

#include <cassert>

namespace sonarfleet::security {

Digest HmacSha256(const std::vector<uint8_t>& key, const uint8_t* data, size_t size) {
  Digest out{};
  unsigned int length = 0;
  const uint8_t* ok = HMAC(EVP_sha256(), key.data(), static_cast<int>(key.size()), data, size, out.data(), &length);
  assert(ok != nullptr && length == out.size());
  (void)ok;
  return out;
}

Digest Sha256(const uint8_t* data, size_t size) {
  Digest out{};
  unsigned int length = 0;
  const int ok = EVP_Digest(data, size, out.data(), &length, EVP_sha256(), nullptr);
  assert(ok == 1 && length == out.size());
  (void)ok;
  return out;
}

bool DigestsEqual(const uint8_t* a, const uint8_t* b) { return CRYPTO_memcmp(a, b, 32) == 0; }

}  // namespace sonarfleet::security
