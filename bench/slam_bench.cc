// Laser SLAM front end (issue 3 item 8) on the real Intel Research Lab log (910 keyframed
// scans, odometry prior): the scan-matching time per scan (correlative search + Gauss-Newton,
// without the map update) and the offline throughput of the whole front end (matching + map
// updates) as a multiple of the log's real time.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "bench_json.h"
#include "core/io/carmen_log.h"
#include "core/slam/slam_front_end.h"

namespace sonarfleet::bench {
namespace {

const io::CarmenLog& Intel() {
  static const io::CarmenLog* log = [] {
    auto l = io::LoadCarmenLog(std::string(SONARFLEET_SHARED_DATA_DIR) + "/carmen-corrected/intel-corrected.log.gz");
    if (!l) {
      std::fprintf(stderr, "slam_bench: %s\n", l.error().c_str());
      std::exit(1);
    }
    return new io::CarmenLog(std::move(*l));
  }();
  return *log;
}

sensors::LaserScan ToScan(const io::CarmenScan& c) {
  sensors::LaserScan s;
  s.angle_min_rad = c.angle_min_rad;
  s.angle_increment_rad = c.angle_increment_rad;
  s.range_max_m = c.max_range_m;
  s.ranges = c.ranges_m;
  s.mount = c.laser_offset;
  return s;
}

std::vector<double>& MatchTimesMs() {
  static std::vector<double> v;
  return v;
}
double g_log_duration_s = 0;
double g_offline_s_per_log = 0;

// One iteration = one scan of the log, in order (the map grows as it would online). Only
// ScanMatcher::Match is timed (manual time); the front end then takes the scan untimed.
void BM_MatchScanIntel(benchmark::State& state) {
  const auto& log = Intel();
  slam::SlamFrontEndOptions options;
  slam::SlamFrontEnd front_end(options);
  const slam::ScanMatcher matcher(options.matcher);
  size_t k = 0;
  geometry::Pose2 last_odometry;
  MatchTimesMs().clear();
  for (auto _ : state) {
    if (k == log.scans.size()) {  // start the log again with a fresh map
      front_end = slam::SlamFrontEnd(options);
      k = 0;
    }
    const auto& c = log.scans[k];
    const sensors::LaserScan scan = ToScan(c);
    double seconds = 0;
    if (k > 0) {
      const auto points = front_end.ScanPoints(scan, nullptr);
      const geometry::Pose2 prior = front_end.pose() * geometry::Between(last_odometry, c.odometry);
      const auto t0 = std::chrono::steady_clock::now();
      const slam::ScanMatch m = matcher.Match(front_end.map(), points, prior);
      seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      benchmark::DoNotOptimize(m);
      MatchTimesMs().push_back(seconds * 1e3);
    }
    state.SetIterationTime(seconds);
    if (!front_end.AddScan(scan, c.odometry)) state.SkipWithError("AddScan failed");
    last_odometry = c.odometry;
    ++k;
  }
}
BENCHMARK(BM_MatchScanIntel)->UseManualTime()->Unit(benchmark::kMillisecond)->Iterations(910);

// The whole log through the front end, per iteration.
void BM_OfflineIntel(benchmark::State& state) {
  const auto& log = Intel();
  double t_min = 1e300, t_max = -1e300;
  for (const auto& s : log.scans) t_min = std::min(t_min, s.timestamp_s), t_max = std::max(t_max, s.timestamp_s);
  g_log_duration_s = t_max - t_min;  // Intel's timestamps are not monotonic: the span, not last - first
  std::vector<sensors::LaserScan> scans;
  for (const auto& c : log.scans) scans.push_back(ToScan(c));
  for (auto _ : state) {
    const auto t0 = std::chrono::steady_clock::now();
    slam::SlamFrontEnd front_end;
    for (size_t i = 0; i < scans.size(); ++i) benchmark::DoNotOptimize(front_end.AddScan(scans[i], log.scans[i].odometry));
    g_offline_s_per_log = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  }
  state.counters["scans"] = static_cast<double>(scans.size());
}
BENCHMARK(BM_OfflineIntel)->Unit(benchmark::kMillisecond)->Iterations(3);

}  // namespace
}  // namespace sonarfleet::bench

int main(int argc, char** argv) {
  using namespace sonarfleet::bench;
  return RunAndPrintJson(argc, argv, [](const RunTimes& t) {
    std::vector<double> v = MatchTimesMs();
    std::sort(v.begin(), v.end());
    const double median = v.empty() ? NAN : v[v.size() / 2];
    const double p90 = v.empty() ? NAN : v[v.size() * 9 / 10];
    double offline_s = NAN;
    for (const auto& [name, sec] : t)
      if (name.rfind("BM_OfflineIntel", 0) == 0) offline_s = sec;
    const double n = static_cast<double>(Intel().scans.size());
    return "{\"match_ms_median\": " + JsonNumber(median) + ", \"match_ms_p90\": " + JsonNumber(p90) +
           ", \"offline_ms_per_scan\": " + JsonNumber(offline_s * 1e3 / n) +
           ", \"offline_x_realtime\": " + JsonNumber(g_log_duration_s / offline_s) +
           ", \"log_duration_s\": " + JsonNumber(g_log_duration_s) + ", \"scans\": " + JsonNumber(n) +
           ", \"log\": \"intel\"}";
  });
}
