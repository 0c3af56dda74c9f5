#pragma once
// Runs the registered benchmarks with the console table, then prints ONE JSON object
// on the last line built by `summarize` from the captured runs (scripts/eval reads it).
//
// A benchmark with Repetitions(n) reports n runs under one name (NAME/repeats:n); the
// figure given to `summarize` is the MEDIAN of their per-iteration CPU times (the mean of
// the two middle ones for even n). Aggregate rows (mean, median, stddev) are not counted.
#include <benchmark/benchmark.h>

#include <functional>
#include <map>
#include <string>
#include <vector>

namespace sonarfleet::bench {

// Per-iteration CPU time in seconds of each benchmark, by benchmark name: the median over
// its repetitions.
using RunTimes = std::map<std::string, double>;

// Every repetition's per-iteration CPU time in seconds, by benchmark name, in run order.
using RunSamples = std::map<std::string, std::vector<double>>;

// Appends the iteration runs among `runs` (skipping aggregates and runs without iterations).
void CollectRuns(const std::vector<benchmark::BenchmarkReporter::Run>& runs, RunSamples* samples);

// The median of each name's samples; names without samples are left out.
RunTimes Medians(const RunSamples& samples);

// The median of `v` (mean of the middle two for an even size); NaN when empty.
double Median(std::vector<double> v);

int RunAndPrintJson(int argc, char** argv, const std::function<std::string(const RunTimes&)>& summarize);

// Formats a number for JSON (finite; NaN becomes null).
std::string JsonNumber(double v);

}  // namespace sonarfleet::bench
