#include "bench_json.h"

#include <cmath>
#include <cstdio>
#include <sstream>

namespace sonarfleet::bench {

namespace {

class CapturingReporter : public benchmark::ConsoleReporter {
 public:
  explicit CapturingReporter(RunTimes* times) : times_(times) {}
  void ReportRuns(const std::vector<Run>& runs) override {
    for (const Run& r : runs) {
      if (r.run_type != Run::RT_Iteration || r.iterations == 0) continue;
      // GetAdjustedCPUTime() is per iteration in the run's time unit.
      (*times_)[r.run_name.str()] = r.GetAdjustedCPUTime() / benchmark::GetTimeUnitMultiplier(r.time_unit);
    }
    ConsoleReporter::ReportRuns(runs);
  }

 private:
  RunTimes* times_;
};

}  // namespace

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
  RunTimes times;
  CapturingReporter reporter(&times);
  benchmark::RunSpecifiedBenchmarks(&reporter);
  benchmark::Shutdown();
  std::fflush(stdout);
  std::printf("%s\n", summarize(times).c_str());
  return 0;
}

}  // namespace sonarfleet::bench
