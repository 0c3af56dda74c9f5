#include "calibration-rig/node/slam_reference.h"

#include <gtest/gtest.h>

#include "core/calibration/kinematic_calibration.h"
#include "sim/engine/calibration_run.h"

namespace sonarfleet::rig {
namespace {

// The whole reason for SlamReference's options: on the simulated calibration run (wheels
// and baseline 5 % off nominal) the kinematic fit against the SLAM trajectory must meet
// issue 3's 0.3 % floor. With Hector's defaults and no refinement it returned wheel radii
// of a few mm (the front end lost 1.2 m in the first 6 s); unrefined, the grid's 0.3-0.7 %
// scale error alone misses the floor.
TEST(SlamReference, KinematicFitOnTheSlamTrajectoryMeetsTheFloor) {
  sim::CalibrationSimOptions so;
  so.seed = 1;
  so.reference_noise_m = so.reference_noise_rad = 0.0;
  auto run = sim::RunCalibrationSim(so);
  ASSERT_TRUE(run) << run.error();
  SlamReferenceStats st;
  const auto reference = SlamReference(run->input.scans, run->odometry, {}, &st);
  EXPECT_EQ(st.failed, 0);
  EXPECT_EQ(st.walls.kept, 0);
  ASSERT_EQ(reference.size(), run->input.scans.size());
  auto k = calibration::CalibrateKinematics(reference, run->input.encoders, run->robot.nominal.kinematics, {});
  ASSERT_TRUE(k) << k.error();
  const auto& t = run->robot.truth.kinematics;
  EXPECT_NEAR(k->params.wheel_radius_left_m / t.wheel_radius_left_m, 1.0, 0.003);
  EXPECT_NEAR(k->params.wheel_radius_right_m / t.wheel_radius_right_m, 1.0, 0.003);
  EXPECT_NEAR(k->params.baseline_m / t.baseline_m, 1.0, 0.003);
}

}  // namespace
}  // namespace sonarfleet::rig
