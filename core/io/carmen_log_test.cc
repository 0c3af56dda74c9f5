#include "core/io/carmen_log.h"

#include <gtest/gtest.h>

#include <cmath>

#include "core/common/testing/carmen_lines.h"
#include "core/common/testing/scratch_dir.h"

namespace sonarfleet::io {
namespace {

using geometry::Pose2;

std::string Flaser(const Pose2& p, double t) { return testing_support::CarmenFlaser({1.0, 2.0, 3.0}, p, t); }
std::string Odom(const Pose2& p, double t) { return testing_support::CarmenOdom(p, t); }

TEST(CarmenLog, FlaserGeometryCoversHalfCircleRightToLeft) {
  double min = 0, inc = 0;
  FlaserBeamGeometry(181, &min, &inc);
  EXPECT_DOUBLE_EQ(min, -M_PI / 2);
  EXPECT_DOUBLE_EQ(min + 180 * inc, M_PI / 2);
  FlaserBeamGeometry(360, &min, &inc);
  EXPECT_NEAR(inc, M_PI / 360, 1e-12);
}

// The corrected-log pattern: ODOM before each scan (raw), FLASER (corrected pose),
// ODOM reset to the corrected pose. The raw steps must survive; the reference must not leak.
TEST(CarmenLog, ResetsAfterScansDoNotLeakTheReference) {
  const Pose2 corrected0(10, 5, 0.3), corrected1(11, 5.2, 0.5);
  const Pose2 step(0.5, 0.1, 0.2);  // raw odometry motion between the scans
  std::string text = "# comment\nPARAM a 1 host 0\n";
  text += Odom(Pose2(0, 0, 0), 1.0) + Flaser(corrected0, 1.0) + Odom(corrected0, 0.0) + "NEFF 3\n";
  text += Odom(corrected0 * Pose2(0.2, 0, 0.1), 1.5);  // raw, relative to the reset
  text += Odom(corrected0 * step, 2.0) + Flaser(corrected1, 2.0) + Odom(corrected1, 0.0);
  auto log = ParseCarmenLogText(text, "mem");
  ASSERT_TRUE(log) << log.error();
  ASSERT_EQ(log->scans.size(), 2u);
  EXPECT_EQ(log->resets_removed, 2);
  EXPECT_EQ(log->lines_skipped, 3);
  ASSERT_EQ(log->odometry.size(), 3u);
  const Pose2 raw_step = Between(log->scans[0].odometry, log->scans[1].odometry);
  EXPECT_NEAR(raw_step.x, step.x, 1e-5);
  EXPECT_NEAR(raw_step.y, step.y, 1e-5);
  EXPECT_NEAR(raw_step.theta, step.theta, 1e-5);
  EXPECT_NEAR(log->scans[1].logged_pose.x, 11.0, 1e-6);
  EXPECT_EQ(log->scans[1].ranges_m.size(), 3u);
  EXPECT_FLOAT_EQ(log->scans[1].ranges_m[2], 3.0f);
  // The intermediate ODOM line lies on the same continuous frame.
  const Pose2 mid = Between(log->scans[0].odometry, log->odometry[1].pose);
  EXPECT_NEAR(mid.x, 0.2, 1e-5);
  // File order survives: ODOM(1.0) | scan 0 | ODOM(1.5) ODOM(2.0) | scan 1.
  EXPECT_EQ(log->scans[0].odometry_before, 1u);
  EXPECT_EQ(log->scans[1].odometry_before, 3u);
}

TEST(CarmenLog, LogWithoutResetsKeepsOdometryAsIs) {
  std::string text = Odom(Pose2(1, 2, 0.1), 0.5) + Flaser(Pose2(1, 2, 0.1), 0.5) +
                     Odom(Pose2(1.5, 2, 0.1), 1.0) + Flaser(Pose2(1.5, 2, 0.1), 1.0);
  auto log = ParseCarmenLogText(text, "mem");
  ASSERT_TRUE(log) << log.error();
  EXPECT_EQ(log->resets_removed, 0);
  EXPECT_NEAR(log->scans[1].odometry.x, 1.5, 1e-6);
}

TEST(CarmenLog, RobotLaserCarriesGeometryAndLaserOffset) {
  const std::string text =
      "ROBOTLASER1 0 -1.5 3.0 1.0 30.0 0.01 0 4 1 2 3 4 0 "
      "1.2 0 0 1 0 0 0 0 0 0 0 7.5 host 7.5\n";
  auto log = ParseCarmenLogText(text, "mem");
  ASSERT_TRUE(log) << log.error();
  ASSERT_EQ(log->scans.size(), 1u);
  const CarmenScan& s = log->scans[0];
  EXPECT_DOUBLE_EQ(s.angle_min_rad, -1.5);
  EXPECT_DOUBLE_EQ(s.max_range_m, 30.0);
  EXPECT_NEAR(s.laser_offset.x, 0.2, 1e-9);
  EXPECT_DOUBLE_EQ(s.timestamp_s, 7.5);
}

TEST(CarmenLog, MalformedLinesNameSourceAndLine) {
  auto short_scan = ParseCarmenLogText("PARAM x\nFLASER 5 1 2 3\n", "f.log");
  ASSERT_FALSE(short_scan);
  EXPECT_EQ(short_scan.error().rfind("f.log:2: FLASER", 0), 0u) << short_scan.error();
  auto nan_odom = ParseCarmenLogText("ODOM 1 nan 0 0 0 0 1 h 1\n", "f.log");
  ASSERT_FALSE(nan_odom);
  EXPECT_NE(nan_odom.error().find("f.log:1: ODOM"), std::string::npos);
}

TEST(CarmenLog, LoadsPlainAndGzipFilesAndRejectsMissingOnes) {
  testing_support::ScratchDir dir("carmen_log");
  const std::string plain = dir.Path("a.log");
  dir.Write("a.log", Odom(Pose2(0, 0, 0), 0) + Flaser(Pose2(0, 0, 0), 0));
  auto log = LoadCarmenLog(plain);
  ASSERT_TRUE(log) << log.error();
  EXPECT_EQ(log->scans.size(), 1u);
  EXPECT_FALSE(LoadCarmenLog(dir.Path("missing.log")));
}

// The five real logs: every scan parses, and the raw odometry steps are not the
// reference steps (that would be the leak the README warns about).
TEST(CarmenLog, RealCorrectedLogsParseWithoutLeakingTheReference) {
  for (const char* name : {"intel", "aces", "freiburg-079", "csail", "freiburg-101"}) {
    const std::string path = std::string(SONARFLEET_SHARED_DATA_DIR) + "/carmen-corrected/" + name + "-corrected.log.gz";
    auto log = LoadCarmenLog(path);
    ASSERT_TRUE(log) << log.error();
    ASSERT_GT(log->scans.size(), 200u) << name;
    EXPECT_GE(log->resets_removed, static_cast<int>(log->scans.size()) - 1) << name;
    double differ = 0.0;
    for (size_t k = 1; k < log->scans.size(); ++k) {
      const Pose2 odo = Between(log->scans[k - 1].odometry, log->scans[k].odometry);
      const Pose2 ref = Between(log->scans[k - 1].logged_pose, log->scans[k].logged_pose);
      differ += std::hypot(odo.x - ref.x, odo.y - ref.y);
    }
    EXPECT_GT(differ / (log->scans.size() - 1), 0.005) << name << ": odometry equals the reference";
  }
}

}  // namespace
}  // namespace sonarfleet::io
