#pragma once
// Runs the registered benchmarks with the console table, then prints ONE JSON object
// on the last line built by `summarize` from the captured runs (scripts/eval reads it).
#include <benchmark/benchmark.h>

#include <functional>
#include <map>
#include <string>
#include <vector>

namespace sonarfleet::bench {

// Per-iteration CPU time in seconds of each benchmark run, by benchmark name.
using RunTimes = std::map<std::string, double>;

int RunAndPrintJson(int argc, char** argv, const std::function<std::string(const RunTimes&)>& summarize);

// Formats a number for JSON (finite; NaN becomes null).
std::string JsonNumber(double v);

}  // namespace sonarfleet::bench
