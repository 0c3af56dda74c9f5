#include "core/io/uci_sonar_io.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <map>
#include <string>

#include "core/common/testing/scratch_dir.h"

namespace sonarfleet::io {
namespace {

namespace fs = std::filesystem;

std::string Header() {
  std::string h;
  for (int k = 1; k <= kUciNumSonars; ++k) h += "S" + std::to_string(k) + ",";
  return h + "OUTPUT\n";
}

// A row whose sensor k reads base + 0.01 k.
std::string Row(double base, const std::string& label) {
  std::string r;
  char buf[32];
  for (int k = 0; k < kUciNumSonars; ++k) {
    std::snprintf(buf, sizeof(buf), "%.3f,", base + 0.01 * k);
    r += buf;
  }
  return r + label + "\n";
}

TEST(UciSonarIoTest, ParsesRowsWithHeader) {
  const auto rows =
      ParseUciSonarCsvText(Header() + Row(1.0, "Move-Forward") + Row(2.0, "Slight-Left-Turn"), "t.csv");
  ASSERT_TRUE(rows.ok()) << rows.error();
  ASSERT_EQ(rows->size(), 2u);
  EXPECT_DOUBLE_EQ((*rows)[0].range_m[0], 1.0);
  EXPECT_DOUBLE_EQ((*rows)[0].range_m[23], 1.23);
  EXPECT_DOUBLE_EQ((*rows)[1].range_m[5], 2.05);
  EXPECT_EQ((*rows)[0].motion, UciMotion::kMoveForward);
  EXPECT_EQ((*rows)[1].motion, UciMotion::kSlightLeftTurn);
}

TEST(UciSonarIoTest, HeaderIsOptionalAndCrLfAndBlankLinesAreAccepted) {
  std::string text = Row(0.5, "Sharp-Right-Turn") + "\n" + Row(5.0, "Slight-Right-Turn");
  std::string crlf;
  for (char c : text) crlf += c == '\n' ? std::string("\r\n") : std::string(1, c);
  const auto rows = ParseUciSonarCsvText(crlf, "t.csv");
  ASSERT_TRUE(rows.ok()) << rows.error();
  ASSERT_EQ(rows->size(), 2u);
  EXPECT_EQ((*rows)[0].motion, UciMotion::kSharpRightTurn);
  EXPECT_EQ((*rows)[1].motion, UciMotion::kSlightRightTurn);
  EXPECT_DOUBLE_EQ((*rows)[1].range_m[0], kUciNoEchoRangeM);
}

TEST(UciSonarIoTest, MalformedLinesNameFileAndLine) {
  const std::string ok = Row(1.0, "Move-Forward");
  struct Case {
    std::string bad_line;
    std::string expected;  // part of the message
  };
  std::string short_row = ok.substr(0, ok.find("Move-Forward") - 1) + "\n";  // 24 fields
  std::string not_number = ok;
  not_number.replace(0, 5, "abc");
  std::string negative = "-" + ok;
  std::string empty_field = "," + ok.substr(ok.find(',') + 1);
  const std::vector<Case> cases = {
      {short_row, "expected 25 comma-separated fields"},
      {ok.substr(0, ok.size() - 1) + ",extra\n", "got 26"},
      {not_number, "field 1 (S1) is not a number: 'abc'"},
      {negative, "not a finite non-negative range"},
      {empty_field, "field 1 (S1) is not a number"},
      {Row(1.0, "Fly"), "unknown motion label 'Fly'"},
      {Row(1.0, "Move-Forward").replace(0, 5, "nan"), "not a finite"},
  };
  for (const Case& c : cases) {
    const auto rows = ParseUciSonarCsvText(Header() + ok + c.bad_line + ok, "room.data");
    ASSERT_FALSE(rows.ok()) << c.bad_line;
    EXPECT_NE(rows.error().find("room.data:3: "), std::string::npos) << rows.error();
    EXPECT_NE(rows.error().find(c.expected), std::string::npos) << rows.error();
  }
}

TEST(UciSonarIoTest, AHeaderOnlyOnTheFirstLine) {
  // A non-numeric first field after the first line is an error, not a second header.
  const auto rows = ParseUciSonarCsvText(Row(1.0, "Move-Forward") + Header(), "t.csv");
  ASSERT_FALSE(rows.ok());
  EXPECT_NE(rows.error().find("t.csv:2: field 1 (S1) is not a number"), std::string::npos) << rows.error();
}

TEST(UciSonarIoTest, EmptyInputAndMissingFileAreErrors) {
  EXPECT_FALSE(ParseUciSonarCsvText(Header(), "t.csv").ok());
  EXPECT_FALSE(ParseUciSonarCsvText("", "t.csv").ok());
  const auto missing = ParseUciSonarCsv("/nonexistent/sensor_readings_24.data");
  ASSERT_FALSE(missing.ok());
  EXPECT_EQ(missing.error().rfind("/nonexistent/sensor_readings_24.data: ", 0), 0u) << missing.error();
}

TEST(UciSonarIoTest, ReadsAFile) {
  const testing_support::ScratchDir dir("sonarfleet_uci_sonar_io_test_");
  const std::string path = dir.Write("uci_sonar_io_test.data", Header() + Row(0.75, "Move-Forward"));
  const auto rows = ParseUciSonarCsv(path);
  ASSERT_TRUE(rows.ok()) << rows.error();
  ASSERT_EQ(rows->size(), 1u);
  EXPECT_DOUBLE_EQ((*rows)[0].range_m[1], 0.76);
}

TEST(UciSonarIoRealDataTest, ReadsTheWallFollowingRecording) {
  const fs::path path = fs::path(SONARFLEET_SHARED_DATA_DIR) / "sonar-real" / "sensor_readings_24.data";
  ASSERT_TRUE(fs::exists(path)) << "shared data file " << path
                                << " is missing; CI has it, so this test fails instead of skipping";
  const auto rows = ParseUciSonarCsv(path.string());
  ASSERT_TRUE(rows.ok()) << rows.error();
  ASSERT_EQ(rows->size(), 5456u);  // the UCI description's instance count
  // First and last rows as in the file.
  EXPECT_DOUBLE_EQ(rows->front().range_m[0], 0.438);
  EXPECT_DOUBLE_EQ(rows->front().range_m[23], 0.429);
  EXPECT_EQ(rows->front().motion, UciMotion::kSlightRightTurn);
  EXPECT_DOUBLE_EQ(rows->back().range_m[1], 4.066);
  EXPECT_EQ(rows->back().motion, UciMotion::kSharpRightTurn);
  // Class counts published with the dataset.
  std::map<UciMotion, int> counts;
  int no_echo = 0;
  double min_range = 1e9, max_range = 0.0;
  for (const UciSonarRow& r : *rows) {
    ++counts[r.motion];
    for (double v : r.range_m) {
      no_echo += v >= kUciNoEchoRangeM;
      min_range = std::min(min_range, v);
      max_range = std::max(max_range, v);
    }
  }
  EXPECT_EQ(counts[UciMotion::kMoveForward], 2205);
  EXPECT_EQ(counts[UciMotion::kSharpRightTurn], 2097);
  EXPECT_EQ(counts[UciMotion::kSlightRightTurn], 826);
  EXPECT_EQ(counts[UciMotion::kSlightLeftTurn], 328);
  // Metres, not millimetres or feet: a SCITOS G5 sees walls between ~0.3 and 5 m.
  EXPECT_GT(min_range, 0.3);
  EXPECT_LT(max_range, 5.1);
  // 18129 of the 130944 readings are at or above 5 m (18081 exactly 5.000).
  EXPECT_EQ(no_echo, 18129);
}

}  // namespace
}  // namespace sonarfleet::io
