#include "tools/logstat/log_stats.h"

#include <gtest/gtest.h>

#include <lcm/lcm-cpp.hpp>
#include <sonarfleet/all_types.h>

#include "core/bridge/channels.h"
#include "core/common/testing/scratch_dir.h"
#include "tools/logstat/channel_types.h"

namespace sonarfleet::tools {
namespace {

namespace ch = bridge::channels;

template <typename Msg>
std::vector<uint8_t> Encode(const Msg& msg) {
  std::vector<uint8_t> buf(msg.getEncodedSize());
  EXPECT_EQ(msg.encode(buf.data(), 0, static_cast<int>(buf.size())), static_cast<int>(buf.size()));
  return buf;
}

TEST(ChannelTypes, EveryChannelOfTheTableHasATypeThatDecodes) {
  std::vector<std::string> channels(ch::kAllGlobal.begin(), ch::kAllGlobal.end());
  for (const char* kind : ch::kAllRobotKinds) channels.push_back(ch::RobotChannel(kind, "r0"));
  for (const auto& c : channels) {
    auto type = ChannelType(c);
    ASSERT_TRUE(type.has_value()) << c;
    EXPECT_NE(DecodeProblem(*type, "", 0), "") << c << " decoded from 0 bytes";
  }
  EXPECT_EQ(*ChannelType("SONAR_r0"), "sonar_scan_t");
  EXPECT_EQ(*ChannelType("GROUND_TRUTH_ref"), "ground_truth_t");
  EXPECT_EQ(*ChannelType("UPLOAD_CALIBRATION"), "calibration_t");
  EXPECT_FALSE(ChannelType("FOO").has_value());
  EXPECT_FALSE(ChannelType("SONAR_bad_id").has_value());
  EXPECT_FALSE(ChannelType("SONAR_").has_value());
}

TEST(ChannelTypes, TableChannelsAndTheirDefaultMessagesDecode) {
  const auto channels = TableChannels("r7");
  EXPECT_EQ(channels.size(), ch::kAllGlobal.size() + ch::kAllRobotKinds.size());
  for (const auto& c : channels) {
    const auto type = ChannelType(c);
    ASSERT_TRUE(type.has_value()) << c;
    const auto buf = EncodeDefault(*type);
    ASSERT_FALSE(buf.empty()) << c;
    EXPECT_EQ(DecodeProblem(*type, buf.data(), static_cast<int>(buf.size())), "") << c;
  }
  EXPECT_TRUE(EncodeDefault("nope_t").empty());
}

TEST(ChannelTypes, EveryTypeDecodesItsOwnEncodingAndNoOther) {
#define SF_CHECK(T)                                                                          \
  {                                                                                          \
    const auto buf = Encode(T());                                                            \
    EXPECT_EQ(DecodeProblem(#T, buf.data(), static_cast<int>(buf.size())), "") << #T;        \
    EXPECT_NE(DecodeProblem(#T, buf.data(), static_cast<int>(buf.size()) - 1), "") << #T;     \
  }
  SONARFLEET_FOR_EACH_LCM_TYPE(SF_CHECK)
#undef SF_CHECK
  const auto odom = Encode(odometry_t());
  const std::string wrong = DecodeProblem("sonar_scan_t", odom.data(), static_cast<int>(odom.size()));
  EXPECT_NE(wrong.find("do not decode as sonar_scan_t"), std::string::npos) << wrong;
  std::vector<uint8_t> longer = odom;
  longer.push_back(0);
  longer.push_back(0);
  EXPECT_EQ(DecodeProblem("odometry_t", longer.data(), static_cast<int>(longer.size())),
            "2 trailing bytes after a odometry_t");
  EXPECT_EQ(DecodeProblem("nope_t", odom.data(), 4), "unknown type nope_t");
}

// 10 s of odometry at 50 Hz with the logger asleep for 2 s in the middle, one corrupt
// message, and a channel nobody declared.
TEST(LogStats, CountsRatesGapsAndDecodeFailures) {
  LogStats stats({});
  const auto odom = Encode(odometry_t());
  const auto beat = Encode(heartbeat_t());
  const int64_t t0 = 1'700'000'000'000'000;
  int sent = 0;
  for (int i = 0; i <= 500; ++i) {
    if (i > 200 && i < 300) continue;  // 99 messages missing: one 2 s interval
    stats.Add("ODOM_r0", t0 + i * 20'000, odom.data(), static_cast<int>(odom.size()));
    ++sent;
  }
  for (int i = 0; i < 10; ++i) stats.Add("HEARTBEAT", t0 + i * 1'000'000, beat.data(), static_cast<int>(beat.size()));
  stats.Add("HEARTBEAT", t0 + 10'000'000, beat.data(), 3);
  stats.Add("FOO", t0 + 5'000'000, "x", 1);
  const LogSummary s = stats.Summarize();
  ASSERT_EQ(s.channels.size(), 3u);
  EXPECT_EQ(s.events, sent + 11 + 1);
  EXPECT_EQ(s.decode_failures, 1);
  EXPECT_EQ(s.unknown_channels, 1);
  EXPECT_NEAR(s.duration_s, 10.0, 1e-9);
  const ChannelStats& foo = s.channels[0];
  const ChannelStats& beat_s = s.channels[1];
  const ChannelStats& od = s.channels[2];
  EXPECT_EQ(foo.channel, "FOO");
  EXPECT_EQ(foo.type, "?");
  EXPECT_EQ(foo.decode_failures, 0);
  EXPECT_EQ(od.channel, "ODOM_r0");
  EXPECT_EQ(od.type, "odometry_t");
  EXPECT_EQ(od.count, sent);
  // (count - 1) intervals over 10 s.
  EXPECT_NEAR(od.rate_hz, (sent - 1) / 10.0, 1e-9);
  EXPECT_NEAR(od.median_interval_s, 0.02, 1e-9);
  EXPECT_NEAR(od.max_interval_s, 2.0, 1e-9);
  EXPECT_EQ(od.gaps, 1);
  EXPECT_EQ(od.decode_failures, 0);
  // Heartbeats at 1 Hz: 1 s intervals are no gaps (median 1 s, gap > 5 s).
  EXPECT_EQ(beat_s.count, 11);
  EXPECT_EQ(beat_s.gaps, 0);
  EXPECT_EQ(beat_s.decode_failures, 1);
  EXPECT_NE(beat_s.first_failure.find("3 bytes do not decode as heartbeat_t"), std::string::npos);

  const std::string table = FormatTable(s);
  EXPECT_NE(table.find("undecodable on HEARTBEAT"), std::string::npos) << table;
  EXPECT_NE(table.find("unknown channel FOO"), std::string::npos) << table;
  const std::string json = FormatJson(s);
  EXPECT_EQ(json.front(), '{');
  EXPECT_EQ(json.back(), '}');
  EXPECT_NE(json.find("\"decode_failures\": 1"), std::string::npos) << json;
  EXPECT_NE(json.find("\"ODOM_r0\": {\"type\": \"odometry_t\", \"count\": 402"), std::string::npos) << json;
}

TEST(LogStats, OptionsMoveTheGapThresholdAndBackwardsTimeIsCounted) {
  LogStatsOptions options;
  options.min_gap_s = 0.0;
  options.gap_factor = 1.5;
  LogStats stats(options);
  const auto beat = Encode(heartbeat_t());
  const int n = static_cast<int>(beat.size());
  for (int64_t t : {0, 1'000'000, 2'000'000, 4'000'000, 3'500'000, 5'000'000}) stats.Add("HEARTBEAT", t, beat.data(), n);
  const LogSummary s = stats.Summarize();
  ASSERT_EQ(s.channels.size(), 1u);
  // Sorted: 0 1 2 3.5 4 5 -> intervals 1 1 1.5 0.5 1; median 1, threshold 1.5: none is longer.
  EXPECT_EQ(s.channels[0].gaps, 0);
  EXPECT_EQ(s.channels[0].out_of_order, 1);
  EXPECT_NEAR(s.channels[0].max_interval_s, 1.5, 1e-9);
  EXPECT_NE(FormatTable(s).find("timestamps going backwards on HEARTBEAT: 1"), std::string::npos);
}

TEST(ChannelTypes, MessageUtimeIsTheFieldAfterTheFingerprint) {
  sim_clock_t clock;
  clock.utime = 1'234'567'890'123;
  const auto buf = Encode(clock);
  EXPECT_EQ(MessageUtime(buf.data(), static_cast<int>(buf.size())), clock.utime);
  EXPECT_FALSE(MessageUtime(buf.data(), 15).has_value());
  EXPECT_FALSE(MessageUtime(nullptr, 0).has_value());
}

TEST(LogStats, LcmSelfTestIsNeitherUnknownNorDecoded) {
  LogStats stats({});
  stats.Add(kLcmSelfTest, 0, "junk", 4);
  const LogSummary s = stats.Summarize();
  EXPECT_EQ(s.unknown_channels, 0);
  EXPECT_EQ(s.decode_failures, 0);
}

TEST(LogStats, EmptyInputGivesAnEmptySummary) {
  const LogSummary s = LogStats({}).Summarize();
  EXPECT_EQ(s.events, 0);
  EXPECT_TRUE(s.channels.empty());
  EXPECT_EQ(FormatJson(s), "{\"events\": 0, \"num_channels\": 0, \"duration_s\": 0.000, \"gaps\": 0, "
                           "\"decode_failures\": 0, \"unknown_channels\": 0, \"channels\": {}}");
}

// The same numbers through a real log file, as fleet-logstat reads it.
TEST(LogStats, ReadsWhatLcmLogFileWrote) {
  testing_support::ScratchDir dir("sonarfleet_logstat_test_");
  const auto scan = Encode(sonar_scan_t());
  {
    lcm::LogFile log(dir.Path("a.lcmlog"), "w");
    ASSERT_TRUE(log.good());
    for (int i = 0; i < 40; ++i) {
      lcm::LogEvent ev;
      ev.eventnum = i;
      ev.timestamp = 1000 + i * 50'000;  // 20 Hz
      ev.channel = "SONAR_r1";
      ev.datalen = static_cast<int32_t>(scan.size());
      ev.data = const_cast<uint8_t*>(scan.data());
      log.writeEvent(&ev);
    }
  }
  lcm::LogFile log(dir.Path("a.lcmlog"), "r");
  ASSERT_TRUE(log.good());
  LogStats stats({});
  while (const lcm::LogEvent* ev = log.readNextEvent()) stats.Add(ev->channel, ev->timestamp, ev->data, ev->datalen);
  const LogSummary s = stats.Summarize();
  ASSERT_EQ(s.channels.size(), 1u);
  EXPECT_EQ(s.channels[0].count, 40);
  EXPECT_NEAR(s.channels[0].rate_hz, 20.0, 1e-9);
  EXPECT_EQ(s.decode_failures, 0);
}

}  // namespace
}  // namespace sonarfleet::tools
