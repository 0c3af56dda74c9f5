#include "core/localization/sonar_likelihood.h"

#include <algorithm>
#include <cmath>

namespace sonarfleet::localization {

SonarLikelihood::SonarLikelihood(const SonarRangeTable& table, const SonarLikelihoodOptions& o)
    : step_m_(table.options().range_step_m) {
  const double max_range = table.sonar().max_range_m;
  num_valid_codes_ = static_cast<int>(std::floor(max_range / step_m_)) + 1;
  columns_ = num_valid_codes_ + 1;
  table_.assign(256 * columns_, 0.f);
  std::vector<double> p(columns_);
  for (int code = 0; code < 256; ++code) {
    double p_silent;
    double expected = -1.0;
    if (code <= SonarRangeTable::kMaxRangeCode) {
      expected = table.CodeToRange(static_cast<uint8_t>(code));
      p_silent = std::min(0.95, o.p_lost + o.p_lost_per_m * expected);
    } else if (code == SonarRangeTable::kGrazingOnly) {
      p_silent = o.p_silent_grazing;
    } else {
      p_silent = o.p_silent_nothing;
    }
    // Echo part: mixture over the valid readings, normalized to 1 - p_silent.
    double sum = 0.0;
    for (int z = 0; z < num_valid_codes_; ++z) {
      const double r = z * step_m_;
      double v = o.p_random / max_range;
      v += o.p_short * o.short_decay_per_m * std::exp(-o.short_decay_per_m * r) *
           (expected < 0 || r <= expected ? 1.0 : 0.0);
      if (expected >= 0) {
        const double s = o.sigma_hit_m + o.sigma_hit_per_m * expected;
        v += std::exp(-0.5 * (r - expected) * (r - expected) / (s * s)) / (s * std::sqrt(2.0 * M_PI));
      }
      p[z] = v * step_m_;
      sum += p[z];
    }
    for (int z = 0; z < num_valid_codes_; ++z) p[z] *= (1.0 - p_silent) / sum;
    p[num_valid_codes_] = p_silent;
    for (int z = 0; z < columns_; ++z) table_[code * columns_ + z] = static_cast<float>(std::log(std::max(p[z], 1e-12)));
  }
}

int SonarLikelihood::ReadingCode(double range_m, bool echo) const {
  if (!echo || !(range_m >= 0.0)) return num_valid_codes_;
  const int z = static_cast<int>(std::lround(range_m / step_m_));
  return z >= num_valid_codes_ ? num_valid_codes_ : z;
}

}  // namespace sonarfleet::localization
