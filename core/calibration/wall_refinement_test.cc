#include "core/calibration/wall_refinement.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "core/slam/testing/test_scenes.h"

namespace sonarfleet::calibration {
namespace {

using geometry::Pose2;
constexpr double kDeg = M_PI / 180.0;

// A 6 x 5 m room seen by a 4 m, 240 deg laser from a loop of poses near its walls; the
// input trajectory is the truth stretched by 1 % about the first pose (what the grid
// matcher does on the calibration run) plus 5 mm / 0.1 deg of noise. The refinement must
// bring the scale back within the laser's own accuracy.
struct RoomRun {
  std::vector<sensors::LaserScan> scans;
  std::vector<geometry::StampedPose> truth, input;
};

RoomRun MakeRun(double stretch) {
  const auto scene = slam::testing::SceneWithWalls(
      {slam::testing::Wall(-1.2, -2.5, 4.8, -2.5), slam::testing::Wall(4.8, -2.5, 4.8, 2.5),
       slam::testing::Wall(4.8, 2.5, -1.2, 2.5), slam::testing::Wall(-1.2, 2.5, -1.2, -2.5)});
  sensors::LaserModelOptions laser = slam::testing::TestLaser(4.0);
  laser.angle_min_rad = -120 * kDeg;
  laser.angle_increment_rad = 0.36 * kDeg;
  laser.num_beams = 667;
  std::mt19937_64 rng(11);
  std::normal_distribution<double> n(0.0, 1.0);
  RoomRun run;
  // A rectangle 0.8 m inside the walls (from there the 4 m laser never sees the opposite
  // wall), then a turn on the spot at the centre, from where it sees both: what fixes the
  // room's size, as the calibration manoeuvre's turns at the centre do.
  const std::vector<Eigen::Vector2d> corners = {{-0.4, -1.7}, {4.0, -1.7}, {4.0, 1.7}, {-0.4, 1.7}};
  int64_t t = 0;
  for (int side = 0; side < 4; ++side) {
    const Eigen::Vector2d a = corners[side], b = corners[(side + 1) % 4];
    const double heading = std::atan2(b.y() - a.y(), b.x() - a.x());
    for (int k = 0; k < 30; ++k) {
      const Eigen::Vector2d p = a + (b - a) * (k / 30.0);
      const Pose2 truth(p.x(), p.y(), heading + 0.3 * std::sin(k * 0.4));
      sensors::LaserScan scan = slam::testing::ScanAt(scene, truth, laser, rng, Pose2(0.05, 0, 0));
      scan.utime = t;
      run.scans.push_back(scan);
      run.truth.push_back({t, truth});
      t += 100000;
    }
  }
  for (int k = 0; k < 40; ++k) {
    const Pose2 truth(1.8, 0.0, k * 9 * kDeg);
    sensors::LaserScan scan = slam::testing::ScanAt(scene, truth, laser, rng, Pose2(0.05, 0, 0));
    scan.utime = t;
    run.scans.push_back(scan);
    run.truth.push_back({t, truth});
    t += 100000;
  }
  const Pose2 origin = run.truth.front().pose;
  for (const auto& tp : run.truth) {
    const Pose2 rel = geometry::Between(origin, tp.pose);
    const Pose2 stretched(stretch * rel.x + 0.005 * n(rng), stretch * rel.y + 0.005 * n(rng),
                          rel.theta + 0.1 * kDeg * n(rng));
    run.input.push_back({tp.utime, origin * stretched});
  }
  return run;
}

// Path length over windows of 20 poses, estimate / truth.
double Scale(const std::vector<geometry::StampedPose>& est, const std::vector<geometry::StampedPose>& truth) {
  double de = 0, dt = 0;
  for (size_t i = 0; i + 20 < est.size(); ++i) {
    de += (est[i + 20].pose.translation() - est[i].pose.translation()).norm();
    dt += (truth[i + 20].pose.translation() - truth[i].pose.translation()).norm();
  }
  return de / dt;
}

TEST(WallRefinement, RemovesAScaleErrorOfTheTrajectory) {
  const RoomRun run = MakeRun(1.01);
  ASSERT_NEAR(Scale(run.input, run.truth), 1.01, 0.002);
  WallRefinementStats st;
  const std::vector<geometry::StampedPose> out = RefineTrajectoryOnWalls(run.scans, run.input, {}, &st);
  ASSERT_EQ(out.size(), run.input.size());
  EXPECT_EQ(st.scans, 160);
  EXPECT_EQ(st.walls, 4);
  EXPECT_EQ(st.kept, 0);
  // 1 cm laser noise on hundreds of points per scan: the scale to well under 0.3 %.
  EXPECT_NEAR(Scale(out, run.truth), 1.0, 0.003);
  for (size_t i = 0; i < out.size(); ++i) EXPECT_EQ(out[i].utime, run.input[i].utime);
}

TEST(WallRefinement, KeepsPosesWithoutScansOrWallsAndHandlesEmptyInput) {
  WallRefinementStats st;
  EXPECT_TRUE(RefineTrajectoryOnWalls({}, {}, {}, &st).empty());
  const RoomRun run = MakeRun(1.0);
  // No scan has a pose at its time: nothing is refined, the trajectory comes back as it was.
  std::vector<geometry::StampedPose> shifted = run.input;
  for (auto& p : shifted) p.utime += 1;
  const auto out = RefineTrajectoryOnWalls(run.scans, shifted, {}, &st);
  EXPECT_EQ(st.scans, 0);
  ASSERT_EQ(out.size(), shifted.size());
  for (size_t i = 0; i < out.size(); ++i) EXPECT_EQ(out[i].pose.x, shifted[i].pose.x);
}

}  // namespace
}  // namespace sonarfleet::calibration
