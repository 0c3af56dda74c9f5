#pragma once
// Statistics of a sonar ring's readings over time, to compare a simulated sonar model
// with real recordings: how often no echo comes back, how the ranges are distributed,
// and how much a reading moves between consecutive samples (noise plus motion), with
// the isolated outliers ("spikes") that specular reflections and late echoes produce.
// Pure: the caller turns its data (simulated scans, a real log) into RangeSamples.
#include <cstdint>
#include <vector>

namespace sonarfleet::sensors {

// One reading of one sensor: a range, or no echo.
struct RangeSample {
  double range_m = 0.0;  // meaningful only when `echo`
  bool echo = false;
};

// frames[t][k]: sensor k at sample t. Every frame has the same number of sensors.
using RingSequence = std::vector<std::vector<RangeSample>>;

struct SonarStatisticsOptions {
  // Upper edges of the range histogram's bins; the last bin is [last edge, inf).
  // Default bins: [0, 0.5), [0.5, 1), [1, 2), [2, 3), [3, inf) m.
  std::vector<double> histogram_edges_m = {0.5, 1.0, 2.0, 3.0};
  // A spike: a valid reading more than spike_jump_m from BOTH its valid neighbours in
  // time, which agree with each other within spike_neighbour_agreement_m.
  double spike_jump_m = 0.5;
  double spike_neighbour_agreement_m = 0.1;
};

struct SonarStatistics {
  int num_sensors = 0;
  int64_t readings = 0;  // frames x sensors
  int64_t no_echo = 0;
  double no_echo_rate = 0.0;                    // no_echo / readings; 0 when there are none
  std::vector<double> no_echo_rate_per_sensor;  // size num_sensors

  int64_t valid = 0;                      // readings with an echo
  std::vector<double> histogram_edges_m;  // copied from the options
  std::vector<double> range_hist;         // fraction of the VALID readings per bin; sums to 1 (or all 0)

  // |r(t+1) - r(t)| over pairs of consecutive samples of one sensor that are both valid.
  int64_t steps = 0;
  double step_abs_median_m = 0.0;  // 0 when steps == 0
  double step_abs_p90_m = 0.0;
  // Median |step| per histogram bin of the earlier reading's range (0 for an empty bin):
  // with white range noise of std sigma(r) and no motion it is 0.954 sigma(r); motion
  // only adds, so on a moving robot it bounds the frame-to-frame noise from above.
  std::vector<double> step_abs_median_by_range_m;

  // |r(t+1) - 2 r(t) + r(t-1)| over three consecutive valid samples of one sensor: motion
  // at constant speed cancels, white noise of std sigma gives a half-normal with scale
  // sqrt(6) sigma, so WhiteNoiseStdFromSecondDifference(median) estimates sigma.
  int64_t second_differences = 0;
  double second_diff_abs_median_m = 0.0;
  std::vector<double> second_diff_abs_median_by_range_m;  // per bin of r(t); 0 for an empty bin

  // Spikes among the valid readings whose two neighbours in time are valid too.
  int64_t spike_candidates = 0;
  int64_t spikes = 0;
  int64_t spikes_long = 0;  // of which the spike is longer than its neighbours (late echo, multipath)
  double spike_rate = 0.0;  // spikes / spike_candidates; 0 when there are no candidates

  // Dropouts: among the samples whose two neighbours in time are valid and agree within
  // spike_neighbour_agreement_m (the surface is plainly there), the share with no echo.
  int64_t isolated_no_echo_candidates = 0;
  int64_t isolated_no_echo = 0;
  double isolated_no_echo_rate = 0.0;
  // The same per histogram bin of the neighbours' mean range (0 for an empty bin).
  std::vector<double> isolated_no_echo_rate_by_range;
};

// Percentile q in [0, 1] of `values` by linear interpolation between order statistics
// (Hyndman & Fan 1996 type 7, numpy's default). 0 for an empty input.
double Percentile(std::vector<double> values, double q);

// sigma of white noise whose second differences have this median |.|:
// median / (0.67449 sqrt(6)), 0.67449 being the standard normal's 75th percentile.
double WhiteNoiseStdFromSecondDifference(double second_diff_abs_median_m);

// Statistics of a ring's readings. Frames must all have the same size (asserted).
SonarStatistics ComputeSonarStatistics(const RingSequence& frames,
                                       const SonarStatisticsOptions& options = {});

}  // namespace sonarfleet::sensors
