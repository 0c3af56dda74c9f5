#include "core/slam/trajectory_metrics.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace sonarfleet::slam {
namespace {

using geometry::Pose2;

std::vector<Pose2> Square(int n) {
  std::vector<Pose2> poses;
  Pose2 p(1, 2, 0.3);
  for (int i = 0; i < n; ++i) {
    poses.push_back(p);
    p = p * Pose2(0.5, 0.0, (i % 5 == 4) ? M_PI / 2 : 0.05);
  }
  return poses;
}

// A rigidly moved copy of the reference has no relative error and, once aligned, no
// absolute error; the alignment found is the inverse of the motion applied.
TEST(TrajectoryMetrics, RigidlyMovedCopyHasNoError) {
  const auto ref = Square(40);
  const Pose2 motion(3.0, -7.0, 1.1);
  std::vector<Pose2> est;
  for (const auto& p : ref) est.push_back(motion * p);
  for (int d : {1, 5, 20}) {
    auto rpe = ComputeRelativePoseError(est, ref, d);
    ASSERT_TRUE(rpe) << rpe.error();
    EXPECT_EQ(rpe->num_pairs, 40 - d);
    EXPECT_NEAR(rpe->mean_translation_m, 0.0, 1e-9);
    EXPECT_NEAR(rpe->mean_rotation_deg, 0.0, 1e-9);
  }
  auto ate = ComputeAbsoluteTrajectoryError(est, ref);
  ASSERT_TRUE(ate) << ate.error();
  EXPECT_NEAR(ate->rmse_m, 0.0, 1e-9);
  const Pose2 inv = motion.Inverse();
  EXPECT_NEAR(ate->alignment.x, inv.x, 1e-9);
  EXPECT_NEAR(ate->alignment.y, inv.y, 1e-9);
  EXPECT_NEAR(geometry::NormalizeAngle(ate->alignment.theta - inv.theta), 0.0, 1e-9);
}

// Every step of the estimate is 3 cm longer and 0.5 deg more turned than the reference's:
// the 1-step error is exactly that; the 5-step error grows with the turn.
TEST(TrajectoryMetrics, ConstantStepErrorIsTheOneStepError) {
  const auto ref = Square(30);
  std::vector<Pose2> est = {ref[0]};
  const Pose2 bias(0.03, 0.0, 0.5 * M_PI / 180);
  for (size_t i = 1; i < ref.size(); ++i) est.push_back(est.back() * Between(ref[i - 1], ref[i]) * bias);
  auto rpe1 = ComputeRelativePoseError(est, ref, 1);
  ASSERT_TRUE(rpe1);
  // E = step^-1 * step * bias = bias.
  EXPECT_NEAR(rpe1->mean_translation_m, 0.03, 1e-9);
  EXPECT_NEAR(rpe1->max_translation_m, 0.03, 1e-9);
  EXPECT_NEAR(rpe1->mean_rotation_deg, 0.5, 1e-9);
  auto rpe5 = ComputeRelativePoseError(est, ref, 5);
  ASSERT_TRUE(rpe5);
  EXPECT_NEAR(rpe5->mean_rotation_deg, 2.5, 1e-9);
  EXPECT_GT(rpe5->mean_translation_m, 3 * rpe1->mean_translation_m);  // accumulates (less than 5x: turns)
}

// Zero-mean noise on positions: the aligned RMSE is the noise's RMS (2D: sigma * sqrt(2)),
// within sampling error for 2000 poses.
TEST(TrajectoryMetrics, AteOfNoisyPositionsIsTheNoiseRms) {
  const auto ref = Square(2000);
  std::mt19937_64 rng(3);
  std::normal_distribution<double> noise(0.0, 0.05);
  std::vector<Pose2> est;
  for (const auto& p : ref) est.push_back(Pose2(p.x + noise(rng), p.y + noise(rng), p.theta));
  auto ate = ComputeAbsoluteTrajectoryError(est, ref);
  ASSERT_TRUE(ate);
  EXPECT_NEAR(ate->rmse_m, 0.05 * std::sqrt(2.0), 0.005);
}

TEST(TrajectoryMetrics, RejectsMismatchedOrTooShortInput) {
  const auto ref = Square(10);
  std::vector<Pose2> shorter(ref.begin(), ref.begin() + 9);
  auto a = ComputeRelativePoseError(shorter, ref, 1);
  ASSERT_FALSE(a);
  EXPECT_NE(a.error().find("differ"), std::string::npos) << a.error();
  EXPECT_FALSE(ComputeRelativePoseError(ref, ref, 0));
  EXPECT_FALSE(ComputeRelativePoseError(ref, ref, 10));
  EXPECT_FALSE(ComputeAbsoluteTrajectoryError(shorter, ref));
  EXPECT_FALSE(ComputeAbsoluteTrajectoryError({Pose2()}, {Pose2()}));
}

}  // namespace
}  // namespace sonarfleet::slam
