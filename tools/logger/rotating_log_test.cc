#include "tools/logger/rotating_log.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <lcm/lcm-cpp.hpp>

#include "core/common/testing/scratch_dir.h"

namespace sonarfleet::tools {
namespace {

// Events of one file: (channel, timestamp, first payload byte), in order.
std::vector<std::tuple<std::string, int64_t, int>> ReadAll(const std::string& path) {
  std::vector<std::tuple<std::string, int64_t, int>> out;
  lcm::LogFile f(path, "r");
  EXPECT_TRUE(f.good()) << path;
  while (const lcm::LogEvent* e = f.readNextEvent())
    out.emplace_back(e->channel, e->timestamp, e->datalen > 0 ? static_cast<const uint8_t*>(e->data)[0] : -1);
  return out;
}

TEST(RotatingLogTest, SplitsPastTheLimitAndLosesNothing) {
  testing_support::ScratchDir dir("rotating_log");
  RotatingLogOptions o;
  o.path = dir.path() + "/run.lcmlog";
  o.split_bytes = 10000;
  auto log = RotatingLog::Open(o);
  ASSERT_TRUE(log.ok()) << log.error();
  // 300 events of 28 + 9 + 200 = 237 bytes: 42 fit in 10000 bytes, so 8 files (7 full, one of 6).
  std::vector<uint8_t> payload(200);
  for (int i = 0; i < 300; ++i) {
    payload[0] = static_cast<uint8_t>(i % 256);
    ASSERT_TRUE((*log)->Write("STATUS_r" + std::to_string(i % 10), 1000 + i, payload.data(), 200).ok());
  }
  (*log)->Close();
  const auto files = (*log)->files();
  ASSERT_EQ(files.size(), 8u);
  EXPECT_EQ(files[0], o.path + ".00");
  EXPECT_EQ(files[7], o.path + ".07");
  EXPECT_EQ((*log)->events(), 300);
  int next = 0;
  for (const auto& f : files) {
    EXPECT_LE(std::filesystem::file_size(f), 10000u) << f;
    for (const auto& [channel, t, first] : ReadAll(f)) {
      EXPECT_EQ(t, 1000 + next);  // every event once, in order, across the switches
      EXPECT_EQ(first, next % 256);
      EXPECT_EQ(channel, "STATUS_r" + std::to_string(next % 10));
      ++next;
    }
  }
  EXPECT_EQ(next, 300);
  EXPECT_EQ(std::filesystem::file_size(files[0]), 42u * 237u);  // the size the writer counts
}

TEST(RotatingLogTest, OneFileWithoutSplitAndRefusesToOverwrite) {
  testing_support::ScratchDir dir("rotating_log");
  RotatingLogOptions o;
  o.path = dir.path() + "/one.lcmlog";
  {
    auto log = RotatingLog::Open(o);
    ASSERT_TRUE(log.ok()) << log.error();
    const char data[] = "abc";
    for (int i = 0; i < 1000; ++i) ASSERT_TRUE((*log)->Write("X", i, data, 3).ok());
    EXPECT_EQ((*log)->files().size(), 1u);
  }
  EXPECT_EQ(ReadAll(o.path).size(), 1000u);
  auto again = RotatingLog::Open(o);
  ASSERT_FALSE(again.ok());
  EXPECT_NE(again.error().find("one.lcmlog: exists already"), std::string::npos) << again.error();
  o.overwrite = true;
  EXPECT_TRUE(RotatingLog::Open(o).ok());
  o.path = dir.path() + "/no/such/dir/x.lcmlog";
  auto bad = RotatingLog::Open(o);
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.error().find("cannot create"), std::string::npos) << bad.error();
  o.path = "";
  EXPECT_FALSE(RotatingLog::Open(o).ok());
}

TEST(RotatingLogTest, AnEventLargerThanTheLimitGetsAFileOfItsOwn) {
  testing_support::ScratchDir dir("rotating_log");
  RotatingLogOptions o;
  o.path = dir.path() + "/big.lcmlog";
  o.split_bytes = 100;
  auto log = RotatingLog::Open(o);
  ASSERT_TRUE(log.ok());
  std::vector<uint8_t> big(500), small(10);
  ASSERT_TRUE((*log)->Write("A", 1, small.data(), 10).ok());
  ASSERT_TRUE((*log)->Write("A", 2, big.data(), 500).ok());
  ASSERT_TRUE((*log)->Write("A", 3, small.data(), 10).ok());
  (*log)->Close();
  ASSERT_EQ((*log)->files().size(), 3u);
  EXPECT_EQ(ReadAll((*log)->files()[1]).size(), 1u);
}

}  // namespace
}  // namespace sonarfleet::tools
