#pragma once
// p(z | expected cone range) as a lookup table: one row per SonarRangeTable code, one
// column per quantized reading plus one for "no echo". Beam-model mixture (Thrun,
// Burgard, Fox, Probabilistic Robotics, ch. 6.3) adapted to the cone and to sonar's
// silences: a facing surface gives a Gaussian around its range, unmapped obstacles give
// short readings, anything may give a random one, and the echo may be lost (more often
// far away); where the cone only grazes surfaces silence is likely but late echoes happen.
#include <vector>

#include "core/localization/sonar_range_table.h"

namespace sonarfleet::localization {

struct SonarLikelihoodOptions {
  double sigma_hit_m = 0.06;          // map, table and pose quantization plus sensor noise...
  double sigma_hit_per_m = 0.02;      // ...growing with range
  double p_short = 0.08;              // unmapped obstacles (people, chairs, robots)
  double short_decay_per_m = 1.0;     // exponential rate of short readings
  double p_random = 0.04;             // outliers, crosstalk, late echoes
  double p_lost = 0.03;               // a facing surface that returns nothing...
  double p_lost_per_m = 0.01;         // ...more often far away
  double p_silent_grazing = 0.7;      // silence where only grazing surfaces are in the cone
  double p_silent_nothing = 0.9;      // silence where nothing is within range
};

class SonarLikelihood {
 public:
  SonarLikelihood(const SonarRangeTable& table, const SonarLikelihoodOptions& options = {});
  // Column of a reading; no echo (and anything beyond max range) is the last column.
  int ReadingCode(double range_m, bool echo) const;
  int no_echo_code() const { return num_valid_codes_; }
  // log p(z | code).
  float LogLikelihood(uint8_t code, int reading_code) const { return table_[code * columns_ + reading_code]; }
  const float* Row(uint8_t code) const { return &table_[code * columns_]; }
  int columns() const { return columns_; }

 private:
  double step_m_;
  int num_valid_codes_;  // readings 0 .. max range
  int columns_;
  std::vector<float> table_;
};

}  // namespace sonarfleet::localization
