// The rig's offline chain on a simulated calibration run recorded as an LCM log, as
// scripts/demo runs it: `slam --rig` (nominal wheels) -> `calibrate` -> `slam --rig
// --calibration` (calibrated wheels) -> the trajectory in the map frame given by --start,
// against the simulator's truth. And the refusals of `slam --rig`.
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "calibration-rig/node/calibrate_command.h"
#include "calibration-rig/node/calibration_sim.h"
#include "calibration-rig/node/rig_model.h"
#include "calibration-rig/node/slam_command.h"
#include "core/common/testing/scratch_dir.h"
#include "core/io/trajectory_io.h"
#include "core/mapping/trajectory.h"

namespace sonarfleet::rig {
namespace {

int RunCommand(int (*command)(int, char**), std::vector<std::string> args) {
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  return command(static_cast<int>(argv.size()), argv.data());
}

// Position RMSE of `path` against the truth, and the first pose's offset from `start`.
double Rmse(const std::string& path, const std::vector<sensors::GroundTruth>& truth) {
  std::vector<geometry::StampedPose> t;
  for (const auto& g : truth)
    if (t.empty() || g.utime > t.back().utime) t.push_back({g.utime, g.pose});
  const mapping::Trajectory reference(std::move(t));
  auto poses = io::LoadTrajectory(path);
  EXPECT_TRUE(poses.ok()) << poses.error();
  if (!poses) return INFINITY;
  double se = 0.0;
  int n = 0;
  for (const auto& p : *poses)
    if (const auto r = reference.At(p.utime)) {
      se += (r->translation() - p.pose.translation()).squaredNorm();
      ++n;
    }
  EXPECT_GT(n, 100);
  return n > 0 ? std::sqrt(se / n) : INFINITY;
}

TEST(RigChainTest, SlamCalibrateSlamAgainInTheMapFrame) {
  testing_support::ScratchDir dir("rig_chain");
  sim::CalibrationSimOptions so;
  so.seed = 5;
  auto run = sim::RunCalibrationSim(so);
  ASSERT_TRUE(run.ok()) << run.error();
  const std::string log = dir.Path("calibration.lcmlog");
  ASSERT_TRUE(WriteCalibrationLog(log, *run).ok());
  const geometry::Pose2 start = run->ground_truth.front().pose;
  char start_arg[96];
  std::snprintf(start_arg, sizeof start_arg, "%.6f,%.6f,%.6f", start.x, start.y, start.theta * 180.0 / M_PI);

  const std::string nominal = dir.Path("nominal.txt"), cal = dir.Path("ref.calibration.yaml"),
                    calibrated = dir.Path("calibrated.txt");
  ASSERT_EQ(RunCommand(RunSlamCommand, {"slam", "--rig", "--log", log, "--robot", "ref", "--start", start_arg,
                                 "--trajectory", nominal}),
            0);
  const double nominal_rmse = Rmse(nominal, run->ground_truth);
  EXPECT_LT(nominal_rmse, 0.03);
  ASSERT_EQ(RunCommand(RunCalibrate, {"calibrate", "--log", log, "--trajectory", nominal, "--robot", "ref", "--out", cal}), 0);
  auto model = LoadRigModel("reference", cal);
  ASSERT_TRUE(model.ok()) << model.error();
  const auto& k = model->kinematics;
  const auto& tk = run->robot.truth.kinematics;
  EXPECT_NEAR(k.wheel_radius_left_m / tk.wheel_radius_left_m, 1.0, 0.003);
  EXPECT_NEAR(k.baseline_m / tk.baseline_m, 1.0, 0.003);
  ASSERT_EQ(RunCommand(RunSlamCommand, {"slam", "--rig", "--log", log, "--robot", "ref", "--start", start_arg,
                                 "--calibration", cal, "--trajectory", calibrated}),
            0);
  EXPECT_LT(Rmse(calibrated, run->ground_truth), 0.03);
}

TEST(RigChainTest, RigSlamRefusesBadUsageAndBadInput) {
  testing_support::ScratchDir dir("rig_chain_bad");
  const std::string out = dir.Path("t.txt");
  for (const char* bad_start : {"1,2", "a,b,c", "1,2,nan", "1,2,3,4"})
    EXPECT_EQ(RunCommand(RunSlamCommand, {"slam", "--rig", "--log", "x.lcmlog", "--start", bad_start, "--trajectory", out}), 2)
        << bad_start;
  EXPECT_EQ(RunCommand(RunSlamCommand, {"slam", "--rig", "--carmen", "x.log", "--trajectory", out}), 2);
  EXPECT_EQ(RunCommand(RunSlamCommand, {"slam", "--rig", "--log", "x.lcmlog"}), 2);
  EXPECT_EQ(RunCommand(RunSlamCommand, {"slam", "--rig", "--log", dir.Path("missing.lcmlog"), "--trajectory", out}), 1);
  EXPECT_EQ(RunCommand(RunSlamCommand, {"slam", "--rig", "--log", dir.Path("missing.lcmlog"), "--calibration",
                                 dir.Path("missing.yaml"), "--trajectory", out}),
            1);
  EXPECT_FALSE(LoadRigModel("no-such-model").ok());
  const auto missing = LoadRigModel("reference", dir.Path("missing.yaml"));
  ASSERT_FALSE(missing.ok());
  EXPECT_NE(missing.error().find("missing.yaml"), std::string::npos) << missing.error();
}

}  // namespace
}  // namespace sonarfleet::rig
