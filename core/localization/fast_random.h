#pragma once
// Cheap, reproducible random numbers for the particle filter's hot loops:
// xoshiro128+ (Blackman & Vigna 2018) and standard normals from a stratified
// inverse-CDF table (tails beyond ~3.6 sigma are cut, harmless for motion noise).
#include <array>
#include <cmath>
#include <cstdint>

namespace sonarfleet::localization {

class FastRandom {
 public:
  explicit FastRandom(uint64_t seed);
  uint32_t Next() {
    const uint32_t result = s_[0] + s_[3];
    const uint32_t t = s_[1] << 9;
    s_[2] ^= s_[0];
    s_[3] ^= s_[1];
    s_[1] ^= s_[2];
    s_[0] ^= s_[3];
    s_[2] ^= t;
    s_[3] = (s_[3] << 11) | (s_[3] >> 21);
    return result;
  }
  // Uniform in [0, 1).
  float Uniform() { return (Next() >> 8) * (1.0f / 16777216.0f); }
  // Uniform integer in [0, n).
  uint32_t Below(uint32_t n) { return static_cast<uint32_t>((static_cast<uint64_t>(Next()) * n) >> 32); }
  float Normal() { return NormalTable()[Next() >> (32 - kNormalBits)]; }

 private:
  static constexpr int kNormalBits = 12;
  static const std::array<float, 1 << kNormalBits>& NormalTable();
  uint32_t s_[4];
};

}  // namespace sonarfleet::localization
