#include "core/io/uci_sonar_io.h"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "core/io/number_text.h"

namespace sonarfleet::io {

namespace {

using Rows = std::vector<UciSonarRow>;

constexpr int kNumFields = kUciNumSonars + 1;

std::vector<std::string> SplitCommas(const std::string& line) {
  std::vector<std::string> fields;
  std::string field;
  std::istringstream in(line);
  while (std::getline(in, field, ',')) fields.push_back(field);
  if (!line.empty() && line.back() == ',') fields.emplace_back();  // getline drops a trailing empty field
  return fields;
}

std::string Trim(const std::string& s) {
  const size_t b = s.find_first_not_of(" \t");
  if (b == std::string::npos) return "";
  return s.substr(b, s.find_last_not_of(" \t") - b + 1);
}

// The whole field must be a number (spaces around it allowed).
bool ParseField(const std::string& field, double* value) { return ParseWholeDouble(Trim(field), value); }

UciMotion ParseMotion(const std::string& label) {
  for (UciMotion m : {UciMotion::kMoveForward, UciMotion::kSlightRightTurn, UciMotion::kSharpRightTurn,
                      UciMotion::kSlightLeftTurn})
    if (label == UciMotionName(m)) return m;
  return UciMotion::kUnknown;
}

}  // namespace

const char* UciMotionName(UciMotion motion) {
  switch (motion) {
    case UciMotion::kMoveForward:
      return "Move-Forward";
    case UciMotion::kSlightRightTurn:
      return "Slight-Right-Turn";
    case UciMotion::kSharpRightTurn:
      return "Sharp-Right-Turn";
    case UciMotion::kSlightLeftTurn:
      return "Slight-Left-Turn";
    case UciMotion::kUnknown:
      break;
  }
  return "unknown";
}

Result<Rows> ParseUciSonarCsvText(const std::string& text, const std::string& source) {
  Rows rows;
  std::istringstream in(text);
  std::string line;
  int line_number = 0;
  bool first_content_line = true;
  while (std::getline(in, line)) {
    ++line_number;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (Trim(line).empty()) continue;
    const std::string where = source + ":" + std::to_string(line_number) + ": ";
    const std::vector<std::string> fields = SplitCommas(line);
    if (static_cast<int>(fields.size()) != kNumFields)
      return Result<Rows>::Failure(where + "expected " + std::to_string(kNumFields) +
                                   " comma-separated fields (24 ranges and a label), got " +
                                   std::to_string(fields.size()));
    double value = 0.0;
    const bool header = first_content_line && !ParseField(fields[0], &value);
    first_content_line = false;
    if (header) continue;
    UciSonarRow row;
    for (int k = 0; k < kUciNumSonars; ++k) {
      if (!ParseField(fields[k], &value))
        return Result<Rows>::Failure(where + "field " + std::to_string(k + 1) + " (S" +
                                     std::to_string(k + 1) + ") is not a number: '" + fields[k] + "'");
      if (!std::isfinite(value) || value < 0.0)
        return Result<Rows>::Failure(where + "field " + std::to_string(k + 1) + " (S" +
                                     std::to_string(k + 1) + ") is not a finite non-negative range: '" +
                                     fields[k] + "'");
      row.range_m[k] = value;
    }
    const std::string label = Trim(fields[kUciNumSonars]);
    row.motion = ParseMotion(label);
    if (row.motion == UciMotion::kUnknown)
      return Result<Rows>::Failure(where + "unknown motion label '" + label +
                                   "' (expected Move-Forward, Slight-Right-Turn, Sharp-Right-Turn or "
                                   "Slight-Left-Turn)");
    rows.push_back(row);
  }
  if (rows.empty()) return Result<Rows>::Failure(source + ": no data rows");
  return rows;
}

Result<Rows> ParseUciSonarCsv(const std::string& path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) return Result<Rows>::Failure(path + ": is a directory");
  std::ifstream file(path, std::ios::binary);
  if (!file) return Result<Rows>::Failure(path + ": cannot be opened");
  std::ostringstream buffer;
  buffer << file.rdbuf();
  if (file.bad()) return Result<Rows>::Failure(path + ": read error");
  return ParseUciSonarCsvText(buffer.str(), path);
}

}  // namespace sonarfleet::io
