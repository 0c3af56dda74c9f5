#pragma once
// The UCI "Wall-Following Robot Navigation Data" (Freire, Veloso, Barreto 2009; UCI ML
// repository dataset 194, CC BY 4.0): a SCITOS G5's ring of 24 ultrasonic sensors
// sampled at 9 Hz while it follows a wall, one row per sample:
//   S1,...,S24,OUTPUT        (header, optional)
//   0.438,0.498,...,0.429,Slight-Right-Turn
// Ranges in metres; 5.000 means no echo. OUTPUT is the motion command of that sample.
#include <array>
#include <string>
#include <vector>

#include "core/common/result.h"

namespace sonarfleet::io {

inline constexpr int kUciNumSonars = 24;
// The recording's "no echo" value: a reading at or above it carries no range.
inline constexpr double kUciNoEchoRangeM = 5.0;

enum class UciMotion { kUnknown = 0, kMoveForward, kSlightRightTurn, kSharpRightTurn, kSlightLeftTurn };

// "Move-Forward", "Slight-Right-Turn", "Sharp-Right-Turn", "Slight-Left-Turn".
const char* UciMotionName(UciMotion motion);

struct UciSonarRow {
  std::array<double, kUciNumSonars> range_m{};  // index k = sensor S(k+1)
  UciMotion motion = UciMotion::kUnknown;
};

// Parses the CSV text; `source` names it in errors. The first line may be a header
// (its first field is not a number; it must still have 25 fields). Blank lines and a
// trailing '\r' are ignored. Any other line must hold 24 finite non-negative numbers
// and a known motion label; otherwise the error is "<source>:<line>: <what is wrong>".
Result<std::vector<UciSonarRow>> ParseUciSonarCsvText(const std::string& text, const std::string& source);

// Reads and parses a file (sensor_readings_24.data). Errors start with the path.
Result<std::vector<UciSonarRow>> ParseUciSonarCsv(const std::string& path);

}  // namespace sonarfleet::io
