#include "calibration-rig/node/slam_reference.h"

#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <cstdio>

#include "core/calibration/kinematic_calibration.h"
#include "core/mapping/trajectory.h"
#include "sim/engine/calibration_run.h"
#include "sim/engine/coverage_run.h"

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

// The survey's trajectory against the truth: the scale of the best similarity transform
// (2-D, closed form) and the position RMSE from the start pose, without alignment.
struct SurveyError {
  double scale = NAN, rmse_m = NAN;
};
SurveyError CompareWithTruth(const std::vector<geometry::StampedPose>& slam,
                             const std::vector<geometry::StampedPose>& truth) {
  const mapping::Trajectory t(truth);
  std::vector<std::complex<double>> a, b;  // truth, SLAM in the world frame
  const auto start = t.At(slam.front().utime);
  if (!start) return {};
  const geometry::Pose2 world_from_slam = *start * slam.front().pose.Inverse();
  for (const auto& p : slam)
    if (const auto q = t.At(p.utime)) {
      const geometry::Pose2 w = world_from_slam * p.pose;
      a.emplace_back(q->x, q->y);
      b.emplace_back(w.x, w.y);
    }
  std::complex<double> ma, mb, num;
  double den = 0, se = 0;
  for (size_t i = 0; i < a.size(); ++i) ma += a[i], mb += b[i];
  ma /= double(a.size());
  mb /= double(a.size());
  for (size_t i = 0; i < a.size(); ++i) {
    num += (b[i] - mb) * std::conj(a[i] - ma);
    den += std::norm(a[i] - ma);
    se += std::norm(b[i] - a[i]);
  }
  return {std::abs(num / den), std::sqrt(se / double(a.size()))};
}

// Why the survey has its own options (SurveySlamReferenceOptions): 600 s of the office
// survey on exact wheels. With the calibration run's weak odometry prior the grid matcher
// shortened it by 0.6 % (0.15 m RMSE; 0.66 % and 0.14 m over the whole 1.5 km survey);
// trusting the calibrated wheels keeps it to scale.
TEST(SlamReference, SurveyOnCalibratedWheelsKeepsTheOfficeToScale) {
  auto world = sim::LoadWorld(sim::ResolveWorldPath("office"), {sim::DefaultRobotsDir()});
  ASSERT_TRUE(world.ok()) << world.error();
  // Calibrated perfectly: the odometry's wheels are the true ones.
  const auto ref = sim::ReferenceRobot(world->robots[0].start);
  ASSERT_TRUE(ref.ok()) << ref.error();
  sim::CoverageRunOptions co;
  co.max_sim_time_s = 600.0;
  const sim::CoverageRunResult run = sim::RunCoverage(*world, *ref, co);
  ASSERT_GT(run.distance_m, 150.0);
  SlamReferenceStats survey_stats, calibration_stats;
  const auto survey = SlamReference(run.laser, run.odometry, SurveySlamReferenceOptions(), &survey_stats);
  SlamReferenceOptions weak;  // the calibration run's front end, unrefined
  weak.refine_on_walls = false;
  const auto calibration = SlamReference(run.laser, run.odometry, weak, &calibration_stats);
  ASSERT_FALSE(survey.empty());
  ASSERT_FALSE(calibration.empty());
  const SurveyError s = CompareWithTruth(survey, run.truth), c = CompareWithTruth(calibration, run.truth);
  std::printf("%.0f m of the office survey: scale %.5f, RMSE %.3f m with the survey's options; %.5f, %.3f m with the "
              "calibration run's\n",
              run.distance_m, s.scale, s.rmse_m, c.scale, c.rmse_m);
  EXPECT_EQ(survey_stats.failed, 0);
  EXPECT_NEAR(s.scale, 1.0, 0.001);
  EXPECT_LT(s.rmse_m, 0.06);
  EXPECT_LT(c.scale, 0.997);  // the failure this guards against is still there with the weak prior
}

}  // namespace
}  // namespace sonarfleet::rig
