#include "bench_json.h"

#include <gtest/gtest.h>

#include <cmath>

namespace sonarfleet::bench {
namespace {

using BRun = benchmark::BenchmarkReporter::Run;

BRun FakeRun(const std::string& name, double cpu_s, int64_t iterations, BRun::RunType type = BRun::RT_Iteration) {
  BRun r;
  r.run_name.function_name = name;
  r.run_name.repetitions = "repeats:5";
  r.run_type = type;
  r.iterations = iterations;
  r.time_unit = benchmark::kMillisecond;
  r.cpu_accumulated_time = cpu_s;  // seconds for all iterations
  r.real_accumulated_time = cpu_s;
  return r;
}

TEST(BenchJsonTest, MedianOddEvenEmpty) {
  EXPECT_DOUBLE_EQ(Median({5, 1, 3}), 3);
  EXPECT_DOUBLE_EQ(Median({4, 1, 3, 2}), 2.5);
  EXPECT_DOUBLE_EQ(Median({7}), 7);
  EXPECT_TRUE(std::isnan(Median({})));
}

TEST(BenchJsonTest, KeepsEveryRepetitionAndReportsTheMedian) {
  // Five repetitions of 10 iterations: 1, 9, 2, 8, 3 ms per iteration. The old reporter kept
  // only the last one (3 ms); the median is 3 ms too, so make the last one an outlier.
  std::vector<BRun> runs = {FakeRun("BM_A", 0.010, 10), FakeRun("BM_A", 0.090, 10), FakeRun("BM_A", 0.020, 10),
                           FakeRun("BM_A", 0.080, 10), FakeRun("BM_A", 0.500, 10)};
  // Aggregates (mean, median, stddev) and empty runs are not repetitions.
  runs.push_back(FakeRun("BM_A", 99.0, 10, BRun::RT_Aggregate));
  runs.push_back(FakeRun("BM_A", 1.0, 0));
  BRun failed = FakeRun("BM_A", 1.0, 10);
  failed.error_occurred = true;
  runs.push_back(failed);
  runs.push_back(FakeRun("BM_B", 0.004, 2));
  RunSamples samples;
  CollectRuns(runs, &samples);
  ASSERT_EQ(samples.size(), 2u);
  const std::string a = "BM_A/repeats:5";
  ASSERT_EQ(samples.at(a).size(), 5u);
  EXPECT_NEAR(samples.at(a)[4], 0.050, 1e-12);
  const RunTimes t = Medians(samples);
  EXPECT_NEAR(t.at(a), 0.008, 1e-12);  // median of 1, 9, 2, 8, 50 ms
  EXPECT_NEAR(t.at("BM_B/repeats:5"), 0.002, 1e-12);
}

class Collecting : public benchmark::BenchmarkReporter {
 public:
  bool ReportContext(const Context&) override { return true; }
  void ReportRuns(const std::vector<Run>& runs) override { CollectRuns(runs, &samples); }
  RunSamples samples;
};

TEST(BenchJsonTest, RealRepetitionsAreAllCollected) {
  benchmark::RegisterBenchmark("BM_Tiny", [](benchmark::State& s) {
    for (auto _ : s) benchmark::DoNotOptimize(s.iterations());
  })->Iterations(100)->Repetitions(3)->ReportAggregatesOnly(false);
  Collecting reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  ASSERT_EQ(reporter.samples.count("BM_Tiny/iterations:100/repeats:3"), 1u);
  const auto& v = reporter.samples.at("BM_Tiny/iterations:100/repeats:3");
  ASSERT_EQ(v.size(), 3u);
  const double m = Medians(reporter.samples).at("BM_Tiny/iterations:100/repeats:3");
  int at_most = 0, at_least = 0;
  for (double x : v) {
    at_most += x <= m;
    at_least += x >= m;
  }
  EXPECT_GE(at_most, 2);
  EXPECT_GE(at_least, 2);
}

}  // namespace
}  // namespace sonarfleet::bench
