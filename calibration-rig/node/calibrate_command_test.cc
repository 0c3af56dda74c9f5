// calibration-rig calibrate end to end on a simulated calibration run recorded as an LCM
// log (as lcm-logger would), and its refusals of bad input.
#include "calibration-rig/node/calibrate_command.h"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <lcm/lcm-cpp.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "calibration-rig/node/calibration_sim.h"
#include "core/bridge/channels.h"
#include "core/common/testing/scratch_dir.h"
#include "core/io/calibration_io.h"
#include "core/io/trajectory_io.h"

namespace sonarfleet::rig {
namespace {

constexpr double kDeg = M_PI / 180.0;

int RunCli(std::vector<std::string> args) {
  args.insert(args.begin(), "calibrate");
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  return RunCalibrate(static_cast<int>(argv.size()), argv.data());
}

std::string ReadText(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// The whole offline path: simulated run (wheels 5 % off, every sonar mounted off) ->
// LCM log + reference trajectory -> calibrate from the nominal mounts -> calibration file
// within the floors, and a report with the truth.
TEST(CalibrateCommandTest, CalibratesARecordedSimulatedRun) {
  testing_support::ScratchDir dir("calibrate_command");
  sim::CalibrationSimOptions so;
  so.seed = 2;
  auto run = sim::RunCalibrationSim(so);
  ASSERT_TRUE(run.ok()) << run.error();
  ASSERT_TRUE(run->manoeuvre_done);
  const std::string log = dir.Path("run.lcmlog"), trajectory = dir.Path("trajectory.txt");
  ASSERT_TRUE(WriteCalibrationLog(log, *run).ok());
  ASSERT_TRUE(io::SaveTrajectory(trajectory, run->input.reference, "test").ok());
  const std::string out = dir.Path("ref.calibration.yaml"), report = dir.Path("report.json");
  ASSERT_EQ(RunCli({"--log", log, "--trajectory", trajectory, "--robot", "ref", "--model", "reference", "--out", out,
                 "--report", report, "--world", "calibration-eval"}),
            0);
  const auto c = io::LoadCalibration(out);
  ASSERT_TRUE(c.ok()) << c.error();
  ASSERT_TRUE(c->kinematics.has_value());
  const robot::RobotModel& truth = run->robot.truth;
  EXPECT_NEAR(c->kinematics->wheel_radius_left_m, truth.kinematics.wheel_radius_left_m,
              0.003 * truth.kinematics.wheel_radius_left_m);
  EXPECT_NEAR(c->kinematics->wheel_radius_right_m, truth.kinematics.wheel_radius_right_m,
              0.003 * truth.kinematics.wheel_radius_right_m);
  EXPECT_NEAR(c->kinematics->baseline_m, truth.kinematics.baseline_m, 0.003 * truth.kinematics.baseline_m);
  ASSERT_EQ(c->sonars.size(), truth.sonar.mounts.size());
  for (size_t i = 0; i < c->sonars.size(); ++i) {
    const geometry::Pose2& t = truth.sonar.mounts[i].pose;
    EXPECT_LT((c->sonars[i].pose.translation() - t.translation()).norm(), 0.01) << "sonar " << i;
    EXPECT_LT(std::abs(geometry::NormalizeAngle(c->sonars[i].pose.theta - t.theta)), 0.5 * kDeg) << "sonar " << i;
  }
  const std::string json = ReadText(report);
  EXPECT_NE(json.find("\"truth\""), std::string::npos);
  EXPECT_NE(json.find("\"error_pct\""), std::string::npos);
  EXPECT_NE(json.find("\"error_deg\""), std::string::npos);
  EXPECT_EQ(json.find("\"error\": \""), std::string::npos) << "nothing failed";
}

TEST(CalibrateCommandTest, RefusesBadUsageAndBadInput) {
  testing_support::ScratchDir dir("calibrate_command_bad");
  EXPECT_EQ(RunCli({}), 2);                                          // no --log
  EXPECT_EQ(RunCli({"--log", "x.lcmlog"}), 2);                       // no --trajectory
  EXPECT_EQ(RunCli({"--log", "x", "--trajectory", "y", "--colour", "blue"}), 2);
  EXPECT_EQ(RunCli({"--log", "x", "--trajectory", "y", "--robot", "r_0"}), 2);  // invalid id
  EXPECT_EQ(RunCli({"--help"}), 0);
  const std::string trajectory = dir.Write("t.txt", "0.1 0 0 0\n0.2 0 0 0\n");
  EXPECT_EQ(RunCli({"--log", dir.Path("missing.lcmlog"), "--trajectory", trajectory}), 1);
  EXPECT_EQ(RunCli({"--log", dir.Path("missing.lcmlog"), "--trajectory", dir.Write("bad.txt", "0.1 0 0\n")}), 1);
  EXPECT_EQ(RunCli({"--log", dir.Path("x"), "--trajectory", trajectory, "--model", "no-such-model"}), 1);

  // A log with one undecodable odometry message and nothing else: counted, then refused.
  const std::string log = dir.Path("odd.lcmlog");
  {
    lcm::LogFile f(log, "w");
    ASSERT_TRUE(f.good());
    std::vector<uint8_t> junk = {1, 2, 3};
    lcm::LogEvent ev;
    ev.eventnum = 0;
    ev.timestamp = 1;
    ev.channel = bridge::channels::Odometry("ref");
    ev.datalen = static_cast<int32_t>(junk.size());
    ev.data = junk.data();
    ASSERT_EQ(f.writeEvent(&ev), 0);
  }
  const auto read = ReadCalibrationLog(log, "ref");
  ASSERT_TRUE(read.ok()) << read.error();
  EXPECT_EQ(read->events, 1);
  EXPECT_EQ(read->rejected.Get("undecodable"), 1);
  EXPECT_TRUE(read->input.encoders.empty());
  EXPECT_EQ(RunCli({"--log", log, "--trajectory", trajectory}), 1);
  EXPECT_FALSE(ReadCalibrationLog(dir.Path("missing.lcmlog"), "ref").ok());
}

}  // namespace
}  // namespace sonarfleet::rig
