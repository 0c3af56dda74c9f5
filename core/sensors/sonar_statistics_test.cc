#include "core/sensors/sonar_statistics.h"

#include <gtest/gtest.h>

#include <cmath>
#include <optional>
#include <random>

namespace sonarfleet::sensors {
namespace {

// One sensor's column: a range, or nullopt for no echo.
using Column = std::vector<std::optional<double>>;

RingSequence Ring(const std::vector<Column>& sensors) {
  RingSequence frames(sensors.front().size());
  for (size_t t = 0; t < frames.size(); ++t)
    for (const Column& c : sensors) frames[t].push_back(c[t] ? RangeSample{*c[t], true} : RangeSample{});
  return frames;
}

constexpr std::nullopt_t kNone = std::nullopt;

TEST(PercentileTest, InterpolatesBetweenOrderStatistics) {
  EXPECT_DOUBLE_EQ(Percentile({3.0, 1.0, 2.0, 4.0}, 0.5), 2.5);
  EXPECT_DOUBLE_EQ(Percentile({3.0, 1.0, 2.0, 4.0}, 0.0), 1.0);
  EXPECT_DOUBLE_EQ(Percentile({3.0, 1.0, 2.0, 4.0}, 1.0), 4.0);
  EXPECT_DOUBLE_EQ(Percentile({3.0, 1.0, 2.0, 4.0}, 0.25), 1.75);  // h = 0.75
  EXPECT_DOUBLE_EQ(Percentile({7.0}, 0.9), 7.0);
  EXPECT_DOUBLE_EQ(Percentile({}, 0.5), 0.0);
}

TEST(SonarStatisticsTest, EmptyInputGivesZeros) {
  const SonarStatistics s = ComputeSonarStatistics({});
  EXPECT_EQ(s.readings, 0);
  EXPECT_EQ(s.no_echo_rate, 0.0);
  EXPECT_EQ(s.range_hist.size(), 5u);
  EXPECT_EQ(s.steps, 0);
  EXPECT_EQ(s.spike_rate, 0.0);
}

TEST(SonarStatisticsTest, NoEchoRatesAndHistogramByHand) {
  // sensor 0: 1.0, -, 1.2, -      sensor 1: 0.3, 0.5, -, 3.5
  const RingSequence frames = Ring({{1.0, kNone, 1.2, kNone}, {0.3, 0.5, kNone, 3.5}});
  const SonarStatistics s = ComputeSonarStatistics(frames);
  EXPECT_EQ(s.num_sensors, 2);
  EXPECT_EQ(s.readings, 8);
  EXPECT_EQ(s.no_echo, 3);
  EXPECT_DOUBLE_EQ(s.no_echo_rate, 3.0 / 8.0);
  ASSERT_EQ(s.no_echo_rate_per_sensor.size(), 2u);
  EXPECT_DOUBLE_EQ(s.no_echo_rate_per_sensor[0], 0.5);
  EXPECT_DOUBLE_EQ(s.no_echo_rate_per_sensor[1], 0.25);
  // Valid: 0.3 | 0.5 (an edge belongs to the bin above) | 1.0, 1.2 | - | 3.5.
  EXPECT_EQ(s.valid, 5);
  ASSERT_EQ(s.range_hist.size(), 5u);
  EXPECT_DOUBLE_EQ(s.range_hist[0], 0.2);
  EXPECT_DOUBLE_EQ(s.range_hist[1], 0.2);
  EXPECT_DOUBLE_EQ(s.range_hist[2], 0.4);
  EXPECT_DOUBLE_EQ(s.range_hist[3], 0.0);
  EXPECT_DOUBLE_EQ(s.range_hist[4], 0.2);
  // Only sensor 1's first two samples are a valid consecutive pair: |0.5 - 0.3|.
  EXPECT_EQ(s.steps, 1);
  EXPECT_NEAR(s.step_abs_median_m, 0.2, 1e-12);
  EXPECT_NEAR(s.step_abs_p90_m, 0.2, 1e-12);
  // Sensor 1 at t = 1 has an invalid neighbour; no reading has two valid ones.
  EXPECT_EQ(s.spike_candidates, 0);
}

TEST(SonarStatisticsTest, StepQuantilesByHand) {
  // Steps 0.1, 0.2, 0.3, 0.4: median 0.25; p90 at h = 2.7: 0.3 + 0.7 * 0.1 = 0.37.
  const SonarStatistics s = ComputeSonarStatistics(Ring({{1.0, 1.1, 1.3, 1.6, 2.0}}));
  EXPECT_EQ(s.steps, 4);
  EXPECT_NEAR(s.step_abs_median_m, 0.25, 1e-12);
  EXPECT_NEAR(s.step_abs_p90_m, 0.37, 1e-12);
}

TEST(SonarStatisticsTest, StepsDoNotBridgeNoEchoGaps) {
  // 1.0, -, 3.0: no consecutive valid pair, so no step of 2 m appears.
  const SonarStatistics s = ComputeSonarStatistics(Ring({{1.0, kNone, 3.0}}));
  EXPECT_EQ(s.steps, 0);
  EXPECT_EQ(s.step_abs_p90_m, 0.0);
}

TEST(SonarStatisticsTest, SpikesByHand) {
  //      t: 0    1    2    3     4    5    6     7    8    9
  const Column c = {2.0, 2.0, 3.0, 2.05, 2.6, 2.0, kNone, 2.0, 2.9, 2.0};
  // Candidates (valid with both neighbours valid): t = 1, 2, 3, 4, 8.
  // t=2: 1.0 and 0.95 away, neighbours 2.0 / 2.05 agree -> spike.
  // t=3: 0.95 and 0.55 away, but neighbours 3.0 / 2.6 differ by 0.4 -> not.
  // t=4: 0.55 and 0.6 away, neighbours 2.05 / 2.0 agree -> spike.
  // t=8: 0.9 and 0.9 away, neighbours equal -> spike.
  const SonarStatistics s = ComputeSonarStatistics(Ring({c}));
  EXPECT_EQ(s.spike_candidates, 5);
  EXPECT_EQ(s.spikes, 3);
  EXPECT_EQ(s.spikes_long, 3);
  EXPECT_DOUBLE_EQ(s.spike_rate, 0.6);
}

TEST(SonarStatisticsTest, SpikeThresholdsAreStrictAndInclusive) {
  // A jump of exactly spike_jump_m is not a spike (binary-exact numbers).
  EXPECT_EQ(ComputeSonarStatistics(Ring({{2.0, 2.5, 2.0}})).spikes, 0);
  EXPECT_EQ(ComputeSonarStatistics(Ring({{2.0, 2.5625, 2.0}})).spikes, 1);
  // Neighbours differing by exactly the agreement tolerance still agree.
  SonarStatisticsOptions o;
  o.spike_neighbour_agreement_m = 0.25;
  EXPECT_EQ(ComputeSonarStatistics(Ring({{2.0, 3.0, 2.25}}), o).spikes, 1);
  EXPECT_EQ(ComputeSonarStatistics(Ring({{2.0, 3.0, 2.375}}), o).spikes, 0);
  // Dips count like peaks, but not as long.
  EXPECT_EQ(ComputeSonarStatistics(Ring({{2.0, 1.0, 2.0}})).spikes, 1);
  EXPECT_EQ(ComputeSonarStatistics(Ring({{2.0, 1.0, 2.0}})).spikes_long, 0);
}

TEST(SonarStatisticsTest, StepMediansByRangeBinOfTheEarlierReading) {
  // Steps 0.1 and 1.1 start in [0, 0.5), 0.1 and 0.2 in [1, 2).
  const SonarStatistics s = ComputeSonarStatistics(Ring({{0.3, 0.4, 1.5, 1.6, 1.8}}));
  ASSERT_EQ(s.step_abs_median_by_range_m.size(), 5u);
  EXPECT_NEAR(s.step_abs_median_by_range_m[0], 0.6, 1e-12);
  EXPECT_EQ(s.step_abs_median_by_range_m[1], 0.0);
  EXPECT_NEAR(s.step_abs_median_by_range_m[2], 0.15, 1e-12);
  EXPECT_EQ(s.step_abs_median_by_range_m[4], 0.0);
}

TEST(SonarStatisticsTest, SecondDifferencesCancelSteadyMotion) {
  // A sensor closing on a wall at a constant 0.125 m per sample (binary-exact numbers):
  // every step is 0.125 m, every second difference 0.
  const SonarStatistics ramp = ComputeSonarStatistics(Ring({{1.5, 1.375, 1.25, 1.125, 1.0}}));
  EXPECT_DOUBLE_EQ(ramp.step_abs_median_m, 0.125);
  EXPECT_EQ(ramp.second_differences, 3);
  EXPECT_DOUBLE_EQ(ramp.second_diff_abs_median_m, 0.0);
  // Alternating 1.0, 1.25: second differences |1.0 - 2.5 + 1.0| = 0.5, in bins of r(t).
  const SonarStatistics zigzag = ComputeSonarStatistics(Ring({{1.0, 1.25, 1.0, 1.25, kNone, 1.0}}));
  EXPECT_EQ(zigzag.second_differences, 2);
  EXPECT_DOUBLE_EQ(zigzag.second_diff_abs_median_m, 0.5);
  EXPECT_DOUBLE_EQ(zigzag.second_diff_abs_median_by_range_m[2], 0.5);
  EXPECT_DOUBLE_EQ(zigzag.second_diff_abs_median_by_range_m[1], 0.0);
}

TEST(SonarStatisticsTest, IsolatedNoEchoByHand) {
  //      t: 0    1      2     3    4      5    6    7
  const Column c = {1.0, kNone, 1.05, 1.0, kNone, 1.5, 1.5, 1.5};
  // t=1: neighbours 1.0 / 1.05 agree -> candidate, no echo. t=4: 1.0 / 1.5 disagree.
  // t=6: 1.5 / 1.5 -> candidate with an echo. t=2, 3, 5: a neighbour has no echo.
  const SonarStatistics s = ComputeSonarStatistics(Ring({c}));
  EXPECT_EQ(s.isolated_no_echo_candidates, 2);
  EXPECT_EQ(s.isolated_no_echo, 1);
  EXPECT_DOUBLE_EQ(s.isolated_no_echo_rate, 0.5);
  // By the neighbours' mean range: 1.025 (the gap) and 1.5 (the echo), both in [1, 2).
  ASSERT_EQ(s.isolated_no_echo_rate_by_range.size(), 5u);
  EXPECT_DOUBLE_EQ(s.isolated_no_echo_rate_by_range[2], 0.5);
  EXPECT_EQ(s.isolated_no_echo_rate_by_range[1], 0.0);
  // A gap between two readings near 0.75 m falls in [0.5, 1).
  const SonarStatistics near = ComputeSonarStatistics(Ring({{0.75, kNone, 0.75, 0.75, 0.75}}));
  EXPECT_DOUBLE_EQ(near.isolated_no_echo_rate_by_range[1], 0.5);
  EXPECT_EQ(near.isolated_no_echo_rate_by_range[2], 0.0);
}

TEST(SonarStatisticsTest, CustomHistogramEdges) {
  SonarStatisticsOptions o;
  o.histogram_edges_m = {1.0};
  const SonarStatistics s = ComputeSonarStatistics(Ring({{0.5, 1.5, 2.5, kNone}}), o);
  ASSERT_EQ(s.range_hist.size(), 2u);
  EXPECT_DOUBLE_EQ(s.range_hist[0], 1.0 / 3.0);
  EXPECT_DOUBLE_EQ(s.range_hist[1], 2.0 / 3.0);
}

TEST(SonarStatisticsTest, StepQuantilesMeasureWhiteRangeNoise) {
  // A still sensor with white Gaussian noise sigma: r(t+1) - r(t) ~ N(0, 2 sigma^2), so
  // |step| is half-normal with scale s = sqrt(2) sigma: median 0.6745 s, p90 1.6449 s.
  // Standard error of a sample quantile: sqrt(q (1 - q)) / (sqrt(n) f(x_q)), with the
  // half-normal density f(x) = 2 phi(x / s) / s; tolerances are 5 of those.
  constexpr double kSigma = 0.01;
  constexpr int kN = 20001;
  std::mt19937_64 rng(7);
  std::normal_distribution<double> noise(0.0, kSigma);
  Column c;
  for (int i = 0; i < kN; ++i) c.push_back(2.5 + noise(rng));  // well inside bin [2, 3)
  const SonarStatistics s = ComputeSonarStatistics(Ring({c}));
  ASSERT_EQ(s.steps, kN - 1);
  const double scale = std::sqrt(2.0) * kSigma;
  auto phi = [](double z) { return std::exp(-0.5 * z * z) / std::sqrt(2.0 * M_PI); };
  auto se = [&](double q, double z) {
    return std::sqrt(q * (1 - q)) / (std::sqrt(kN - 1.0) * 2.0 * phi(z) / scale);
  };
  EXPECT_NEAR(s.step_abs_median_m, 0.67449 * scale, 5 * se(0.5, 0.67449));
  EXPECT_NEAR(s.step_abs_p90_m, 1.64485 * scale, 5 * se(0.9, 1.64485));
  EXPECT_NEAR(s.step_abs_median_by_range_m[3], 0.67449 * scale, 5 * se(0.5, 0.67449));
  EXPECT_EQ(s.step_abs_median_by_range_m[2], 0.0);  // empty bins
  EXPECT_EQ(s.spikes, 0);                           // 0.5 m is 35 sigma
  EXPECT_EQ(s.isolated_no_echo, 0);
  // Second differences: scale sqrt(6) sigma, and the estimator inverts that.
  ASSERT_EQ(s.second_differences, kN - 2);
  const double scale2 = std::sqrt(6.0) * kSigma;
  auto se2 = [&](double q, double z) {
    return std::sqrt(q * (1 - q)) / (std::sqrt(kN - 2.0) * 2.0 * phi(z) / scale2);
  };
  EXPECT_NEAR(s.second_diff_abs_median_m, 0.67449 * scale2, 5 * se2(0.5, 0.67449));
  EXPECT_NEAR(s.second_diff_abs_median_by_range_m[3], s.second_diff_abs_median_m, 1e-12);
  EXPECT_NEAR(WhiteNoiseStdFromSecondDifference(s.second_diff_abs_median_m), kSigma,
              5 * se2(0.5, 0.67449) / (0.67449 * std::sqrt(6.0)));
}

}  // namespace
}  // namespace sonarfleet::sensors
