#pragma once
// Numbers in the project's text formats (map YAML, trajectories, CSV): written so they
// read back to the same double, and read only when the whole field is a number.
#include <array>
#include <cerrno>
#include <charconv>
#include <cstdlib>
#include <string>

namespace sonarfleet::io {

// The shortest text that parses back to the same double, so geometry survives a save exactly.
inline std::string ShortestDouble(double v) {
  std::array<char, 64> buf;
  const auto r = std::to_chars(buf.data(), buf.data() + buf.size(), v);
  return std::string(buf.data(), r.ptr);
}

// True when all of `s` is one number (no spaces, no trailing text, in range).
inline bool ParseWholeDouble(const std::string& s, double* out) {
  errno = 0;
  char* end = nullptr;
  *out = std::strtod(s.c_str(), &end);
  return !s.empty() && errno == 0 && end == s.c_str() + s.size();
}

}  // namespace sonarfleet::io
