// Trajectory files: the slam and fleet-agent --replay formats, and every malformed line
// rejected with its line number.
#include "core/io/trajectory_io.h"

#include <gtest/gtest.h>

#include "core/common/testing/scratch_dir.h"

namespace sonarfleet::io {
namespace {

TEST(TrajectoryIoTest, ParsesBothFormatsAndComments) {
  const auto r = ParseTrajectory(
      "# timestamp_s x_m y_m theta_rad\n"
      "1.000000 0.5 -1.25 0.1\n"
      "\n"
      "1.050000 0.6 -1.25 0.2 1   # with fleet-agent's localized flag\n",
      "t.txt");
  ASSERT_TRUE(r.ok()) << r.error();
  ASSERT_EQ(r->size(), 2u);
  EXPECT_EQ((*r)[0].utime, 1000000);
  EXPECT_EQ((*r)[1].utime, 1050000);
  EXPECT_DOUBLE_EQ((*r)[0].pose.y, -1.25);
  EXPECT_DOUBLE_EQ((*r)[1].pose.theta, 0.2);
}

TEST(TrajectoryIoTest, RejectsMalformedLinesNamingTheLine) {
  struct Case {
    const char* text;
    const char* expect;
  } cases[] = {
      {"1 2 3\n", "t.txt:1: expected"},
      {"1 0 0 0\n2 0 0 0 1 7\n", "t.txt:2: expected"},
      {"1 0 zero 0\n", "t.txt:1: y 'zero' is not a number"},
      {"1 0 0 nan\n", "t.txt:1: theta is not finite"},
      {"2 0 0 0\n1 0 0 0\n", "t.txt:2: timestamp 1 is not after"},
      {"1 0 0 0\n1 0 0 0\n", "t.txt:2: timestamp"},
      {"-5 0 0 0\n", "t.txt:1: timestamp -5 s is out of range"},
  };
  for (const auto& c : cases) {
    const auto r = ParseTrajectory(c.text, "t.txt");
    ASSERT_FALSE(r.ok()) << c.text;
    EXPECT_NE(r.error().find(c.expect), std::string::npos) << r.error();
  }
}

TEST(TrajectoryIoTest, LoadsFilesAndNamesMissingOrEmptyOnes) {
  testing_support::ScratchDir dir("trajectory_io_");
  const auto ok = LoadTrajectory(dir.Write("t.txt", "0.5 1 2 3\n"));
  ASSERT_TRUE(ok.ok()) << ok.error();
  EXPECT_EQ(ok->size(), 1u);
  const auto empty = LoadTrajectory(dir.Write("e.txt", "# nothing\n"));
  ASSERT_FALSE(empty.ok());
  EXPECT_NE(empty.error().find("no poses"), std::string::npos);
  const auto missing = LoadTrajectory(dir.Path("missing.txt"));
  ASSERT_FALSE(missing.ok());
  EXPECT_NE(missing.error().find("missing.txt: cannot open"), std::string::npos);
}

TEST(TrajectoryIoTest, SaveAndLoadRoundTrip) {
  testing_support::ScratchDir dir("trajectory_io_round_trip");
  const std::vector<geometry::StampedPose> poses = {{1700000000100000, {1.0, 2.0, 0.5}},
                                                    {1700000000200000, {1.1, 2.05, -3.0}}};
  const std::string path = dir.Path("t.txt");
  ASSERT_TRUE(SaveTrajectory(path, poses, "test").ok());
  const auto r = LoadTrajectory(path);
  ASSERT_TRUE(r.ok()) << r.error();
  ASSERT_EQ(r->size(), 2u);
  EXPECT_EQ((*r)[0].utime, 1700000000100000);
  EXPECT_EQ((*r)[1].utime, 1700000000200000);
  EXPECT_NEAR((*r)[1].pose.theta, -3.0, 1e-6);
  EXPECT_NEAR((*r)[1].pose.y, 2.05, 1e-5);
  EXPECT_FALSE(SaveTrajectory(dir.Path("no/such/dir/t.txt"), poses, "test").ok());
}

}  // namespace
}  // namespace sonarfleet::io
