#include "core/slam/loop_closer.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>

#include "core/slam/testing/test_scenes.h"

namespace sonarfleet::slam {
namespace {

using geometry::Pose2;
constexpr double kDeg = M_PI / 180.0;

struct LoopRun {
  std::vector<Pose2> truth, front_end, corrected;
  LoopCloserStats stats;
};

// Two laps of a 2.5 m circle in the feature room, 0.3 m per scan (105 scans, 33 m). The
// "front end" poses drift by `heading_bias_deg` and 3 mm per step (a lap is 10 deg and about
// 0.5 m off for 0.2 deg); the scans are taken at the true poses.
LoopRun DriveTwoLaps(double heading_bias_deg, double scale_bias_m) {
  const auto scene = testing::SceneWithWalls(testing::FeatureRoomWalls());
  const auto laser = testing::TestLaser(6.0);
  std::mt19937_64 rng(3);
  LoopRun r;
  LoopCloser closer;
  const double step = 0.3 / 2.5;
  for (int k = 0; k < 105; ++k) {
    const double phi = k * step;
    r.truth.emplace_back(2.5 * std::cos(phi), 2.5 * std::sin(phi), geometry::NormalizeAngle(phi + M_PI / 2));
    if (k == 0) r.front_end.push_back(r.truth[0]);
    else
      r.front_end.push_back(r.front_end.back() * geometry::Between(r.truth[k - 1], r.truth[k]) *
                            Pose2(scale_bias_m, 0, heading_bias_deg * kDeg));
    const auto scan = testing::ScanAt(scene, r.truth[k], laser, rng);
    closer.AddScan(r.front_end[k], Eigen::Matrix3d::Identity() * 1e-4, testing::Endpoints(scan), Eigen::Vector2d::Zero(),
                   false);
  }
  closer.Finish();
  r.corrected = closer.CorrectedPoses();
  r.stats = closer.stats();
  return r;
}

double MeanError(const std::vector<Pose2>& a, const std::vector<Pose2>& truth) {
  double sum = 0;
  for (size_t k = 0; k < truth.size(); ++k) sum += (a[k].translation() - truth[k].translation()).norm();
  return sum / truth.size();
}

TEST(LoopCloser, SecondLapClosesTheLoopAndRemovesTheDrift) {
  const LoopRun r = DriveTwoLaps(0.2, 0.003);
  const double before = MeanError(r.front_end, r.truth), after = MeanError(r.corrected, r.truth);
  std::printf("mean position error %.3f m -> %.3f m; %d keyframes, %d candidates, %d verified, %d closures, %d rejected\n",
              before, after, r.stats.keyframes, r.stats.candidates_tested, r.stats.matches_verified,
              r.stats.closures_added, r.stats.closures_rejected);
  ASSERT_GT(before, 0.4);
  EXPECT_GT(r.stats.closures_added, 10);  // the whole second lap overlaps the first
  EXPECT_LT(after, before / 4);
  // Every closure measures the true relative pose to about the matcher's resolution (a few
  // cm on the 5 cm local grid), so what remains is that, spread along the loop.
  EXPECT_LT(after, 0.1);
  for (size_t k = 0; k < r.truth.size(); ++k)
    EXPECT_LT(std::abs(geometry::NormalizeAngle(r.corrected[k].theta - r.truth[k].theta)), 3 * kDeg) << "scan " << k;
}

TEST(LoopCloser, ConsistentTrajectoryIsLeftAlone) {
  const LoopRun r = DriveTwoLaps(0.0, 0.0);
  const double after = MeanError(r.corrected, r.truth);
  std::printf("no drift: mean position error %.4f m; %d closures, %d rejected\n", after, r.stats.closures_added,
              r.stats.closures_rejected);
  EXPECT_GT(r.stats.closures_added, 10);
  EXPECT_EQ(r.stats.closures_rejected, 0);
  EXPECT_LT(after, 0.03);  // the closures' own error, a fraction of a 5 cm cell
}

TEST(LoopCloser, NoClosureBeforeTheMinimumTravel) {
  LoopCloserOptions o;
  LoopCloser closer(o);
  const auto scene = testing::SceneWithWalls(testing::FeatureRoomWalls());
  std::mt19937_64 rng(5);
  // Back and forth over 2 m (under min_travel_m in all): nothing is a candidate.
  for (int k = 0; k < 12; ++k) {
    const Pose2 p(-1.0 + 0.35 * (k % 6), 0.0, 0.0);
    closer.AddScan(p, Eigen::Matrix3d::Identity() * 1e-4, testing::Endpoints(testing::ScanAt(scene, p, testing::TestLaser(6.0), rng)),
                   Eigen::Vector2d::Zero(), false);
  }
  EXPECT_EQ(closer.stats().candidates_tested, 0);
  EXPECT_EQ(closer.CorrectedPoses().size(), 12u);
}

}  // namespace
}  // namespace sonarfleet::slam
