#include "core/io/reference_trajectory_io.h"

#include <gtest/gtest.h>

#include "core/common/testing/scratch_dir.h"

namespace sonarfleet::io {
namespace {

TEST(ReferenceTrajectoryIoTest, RoundTripAndComments) {
  testing_support::ScratchDir dir("trajectory_io");
  const std::vector<calibration::TimedPose> poses = {{1700000000100000, {1.0, 2.0, 0.5}},
                                                     {1700000000200000, {1.1, 2.05, -3.0}}};
  const std::string path = dir.Path("t.txt");
  ASSERT_TRUE(SaveReferenceTrajectory(path, poses, "test").ok());
  const auto r = LoadReferenceTrajectory(path);
  ASSERT_TRUE(r.ok()) << r.error();
  ASSERT_EQ(r->size(), 2u);
  EXPECT_EQ((*r)[0].utime, 1700000000100000);
  EXPECT_EQ((*r)[1].utime, 1700000000200000);
  EXPECT_NEAR((*r)[1].pose.theta, -3.0, 1e-6);
  EXPECT_NEAR((*r)[1].pose.y, 2.05, 1e-5);
  const auto c = LoadReferenceTrajectory(dir.Write("c.txt", "# header\n\n0.1 1 2 0.3  # trailing\n0.2 1 2 0.3\n"));
  ASSERT_TRUE(c.ok()) << c.error();
  EXPECT_EQ(c->size(), 2u);
}

TEST(ReferenceTrajectoryIoTest, BadLinesNameTheFileAndLine) {
  testing_support::ScratchDir dir("trajectory_io_bad");
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"0.1 1 2\n", ":1: expected 4 numbers"},
      {"0.1 1 2 0.3 1\n", ":1: expected 4 numbers"},
      {"0.1 1 2 0.3\n0.2 1 nan 0.3\n", ":2: 'nan' is not a finite number"},
      {"0.1 1 2 0.3\n0.2 1 2x 0.3\n", ":2: '2x'"},
      {"0.2 1 2 0.3\n0.1 1 2 0.3\n", ":2: timestamp does not increase"},
      {"# nothing\n", "no poses"},
  };
  for (const auto& [text, expect] : cases) {
    const std::string path = dir.Write("bad.txt", text);
    const auto r = LoadReferenceTrajectory(path);
    ASSERT_FALSE(r.ok()) << text;
    EXPECT_NE(r.error().find(path), std::string::npos) << r.error();
    EXPECT_NE(r.error().find(expect), std::string::npos) << r.error();
  }
  EXPECT_FALSE(LoadReferenceTrajectory(dir.Path("missing.txt")).ok());
}

}  // namespace
}  // namespace sonarfleet::io
