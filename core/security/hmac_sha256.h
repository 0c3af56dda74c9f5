#pragma once
// SHA-256 and HMAC-SHA256 (FIPS 180-4, RFC 2104) through OpenSSL, and a constant-time compare.
#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace sonarfleet::security {

using Digest = std::array<uint8_t, 32>;

Digest HmacSha256(const std::vector<uint8_t>& key, const uint8_t* data, size_t size);
// Plain SHA-256 (map payloads and chunks are checked against signed hashes).
Digest Sha256(const uint8_t* data, size_t size);

// True when the 32 bytes at a and b are equal; takes the same time wherever they differ.
bool DigestsEqual(const uint8_t* a, const uint8_t* b);

}  // namespace sonarfleet::security
