#include "bench_json.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

namespace sonarfleet::bench {

namespace {

class CapturingReporter : public benchmark::ConsoleReporter {
 public:
  explicit CapturingReporter(RunSamples* samples) : samples_(samples) {}
  void ReportRuns(const std::vector<Run>& runs) override {
    CollectRuns(runs, samples_);
    ConsoleReporter::ReportRuns(runs);
  }

 private:
  RunSamples* samples_;
};

}  // namespace

void CollectRuns(const std::vector<benchmark::BenchmarkReporter::Run>& runs, RunSamples* samples) {
  using Run = benchmark::BenchmarkReporter::Run;
  for (const Run& r : runs) {
    if (r.run_type != Run::RT_Iteration || r.iterations == 0 || r.error_occurred) continue;
    // GetAdjustedCPUTime() is per iteration in the run's time unit.
    (*samples)[r.run_name.str()].push_back(r.GetAdjustedCPUTime() / benchmark::GetTimeUnitMultiplier(r.time_unit));
  }
}

double Median(std::vector<double> v) {
  if (v.empty()) return NAN;
  std::sort(v.begin(), v.end());
  const size_t m = v.size() / 2;
  return v.size() % 2 == 1 ? v[m] : 0.5 * (v[m - 1] + v[m]);
}

RunTimes Medians(const RunSamples& samples) {
  RunTimes out;
  for (const auto& [name, v] : samples)
    if (!v.empty()) out[name] = Median(v);
  return out;
}

std::string JsonNumber(double v) {
  if (!std::isfinite(v)) return "null";
  std::ostringstream s;
  s.precision(6);
  s << v;
  return s.str();
}

int RunAndPrintJson(int argc, char** argv, const std::function<std::string(const RunTimes&)>& summarize) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 2;
  RunSamples samples;
  CapturingReporter reporter(&samples);
  benchmark::RunSpecifiedBenchmarks(&reporter);
  benchmark::Shutdown();
  std::fflush(stdout);
  std::printf("%s\n", summarize(Medians(samples)).c_str());
  return 0;
}

}  // namespace sonarfleet::bench
