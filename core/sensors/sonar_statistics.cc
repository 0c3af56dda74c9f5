#include "core/sensors/sonar_statistics.h"

#include <algorithm>
#include <cassert>
#include <cmath>

namespace sonarfleet::sensors {

double Percentile(std::vector<double> values, double q) {
  if (values.empty()) return 0.0;
  assert(q >= 0.0 && q <= 1.0);
  const double h = q * static_cast<double>(values.size() - 1);
  const size_t lo = static_cast<size_t>(std::floor(h));
  const size_t hi = std::min(lo + 1, values.size() - 1);
  std::nth_element(values.begin(), values.begin() + lo, values.end());
  const double v_lo = values[lo];
  if (hi == lo) return v_lo;
  // The smallest element above position lo is the (lo+1)-th order statistic.
  const double v_hi = *std::min_element(values.begin() + hi, values.end());
  return v_lo + (h - static_cast<double>(lo)) * (v_hi - v_lo);
}

double WhiteNoiseStdFromSecondDifference(double second_diff_abs_median_m) {
  return second_diff_abs_median_m / (0.6744897501960817 * std::sqrt(6.0));
}

SonarStatistics ComputeSonarStatistics(const RingSequence& frames, const SonarStatisticsOptions& options) {
  SonarStatistics s;
  s.histogram_edges_m = options.histogram_edges_m;
  assert(std::is_sorted(s.histogram_edges_m.begin(), s.histogram_edges_m.end()));
  s.range_hist.assign(s.histogram_edges_m.size() + 1, 0.0);
  s.step_abs_median_by_range_m.assign(s.range_hist.size(), 0.0);
  s.second_diff_abs_median_by_range_m.assign(s.range_hist.size(), 0.0);
  s.isolated_no_echo_rate_by_range.assign(s.range_hist.size(), 0.0);
  if (frames.empty()) return s;
  const int n = static_cast<int>(frames.front().size());
  s.num_sensors = n;
  std::vector<int64_t> no_echo_per_sensor(n, 0);
  std::vector<int64_t> bin_counts(s.range_hist.size(), 0);
  std::vector<double> steps;
  std::vector<std::vector<double>> steps_by_bin(s.range_hist.size());
  std::vector<double> second_diffs;
  std::vector<int64_t> isolated_candidates_by_bin(s.range_hist.size(), 0),
      isolated_by_bin(s.range_hist.size(), 0);
  auto bin_of = [&](double range_m) {
    return static_cast<size_t>(
        std::upper_bound(s.histogram_edges_m.begin(), s.histogram_edges_m.end(), range_m) -
        s.histogram_edges_m.begin());
  };
  std::vector<std::vector<double>> second_diffs_by_bin(s.range_hist.size());
  const int64_t num_frames = static_cast<int64_t>(frames.size());

  for (int64_t t = 0; t < num_frames; ++t) {
    const auto& frame = frames[t];
    assert(static_cast<int>(frame.size()) == n);
    for (int k = 0; k < n; ++k) {
      const RangeSample& r = frame[k];
      ++s.readings;
      if (t > 0 && t + 1 < num_frames && frames[t - 1][k].echo && frames[t + 1][k].echo &&
          std::abs(frames[t - 1][k].range_m - frames[t + 1][k].range_m) <=
              options.spike_neighbour_agreement_m) {
        ++s.isolated_no_echo_candidates;
        s.isolated_no_echo += !r.echo;
        const size_t b = bin_of(0.5 * (frames[t - 1][k].range_m + frames[t + 1][k].range_m));
        ++isolated_candidates_by_bin[b];
        isolated_by_bin[b] += !r.echo;
      }
      if (!r.echo) {
        ++s.no_echo;
        ++no_echo_per_sensor[k];
        continue;
      }
      ++s.valid;
      const size_t bin = bin_of(r.range_m);
      ++bin_counts[bin];
      if (t + 1 < num_frames && frames[t + 1][k].echo) {
        steps.push_back(std::abs(frames[t + 1][k].range_m - r.range_m));
        steps_by_bin[bin].push_back(steps.back());
      }
      if (t > 0 && t + 1 < num_frames && frames[t - 1][k].echo && frames[t + 1][k].echo) {
        ++s.spike_candidates;
        const double before = frames[t - 1][k].range_m, after = frames[t + 1][k].range_m;
        second_diffs.push_back(std::abs(after - 2.0 * r.range_m + before));
        second_diffs_by_bin[bin].push_back(second_diffs.back());
        if (std::abs(r.range_m - before) > options.spike_jump_m &&
            std::abs(r.range_m - after) > options.spike_jump_m &&
            std::abs(before - after) <= options.spike_neighbour_agreement_m) {
          ++s.spikes;
          s.spikes_long += r.range_m > before;
        }
      }
    }
  }

  s.no_echo_rate = s.readings > 0 ? static_cast<double>(s.no_echo) / static_cast<double>(s.readings) : 0.0;
  s.no_echo_rate_per_sensor.resize(n);
  for (int k = 0; k < n; ++k)
    s.no_echo_rate_per_sensor[k] =
        static_cast<double>(no_echo_per_sensor[k]) / static_cast<double>(num_frames);
  if (s.valid > 0)
    for (size_t b = 0; b < bin_counts.size(); ++b)
      s.range_hist[b] = static_cast<double>(bin_counts[b]) / static_cast<double>(s.valid);
  for (size_t b = 0; b < steps_by_bin.size(); ++b)
    s.step_abs_median_by_range_m[b] = Percentile(std::move(steps_by_bin[b]), 0.5);
  for (size_t b = 0; b < second_diffs_by_bin.size(); ++b)
    s.second_diff_abs_median_by_range_m[b] = Percentile(std::move(second_diffs_by_bin[b]), 0.5);
  s.second_differences = static_cast<int64_t>(second_diffs.size());
  s.second_diff_abs_median_m = Percentile(std::move(second_diffs), 0.5);
  s.steps = static_cast<int64_t>(steps.size());
  s.step_abs_median_m = Percentile(steps, 0.5);
  s.step_abs_p90_m = Percentile(std::move(steps), 0.9);
  s.spike_rate =
      s.spike_candidates > 0 ? static_cast<double>(s.spikes) / static_cast<double>(s.spike_candidates) : 0.0;
  s.isolated_no_echo_rate =
      s.isolated_no_echo_candidates > 0
          ? static_cast<double>(s.isolated_no_echo) / static_cast<double>(s.isolated_no_echo_candidates)
          : 0.0;
  for (size_t b = 0; b < isolated_by_bin.size(); ++b)
    if (isolated_candidates_by_bin[b] > 0)
      s.isolated_no_echo_rate_by_range[b] =
          static_cast<double>(isolated_by_bin[b]) / static_cast<double>(isolated_candidates_by_bin[b]);
  return s;
}

}  // namespace sonarfleet::sensors
