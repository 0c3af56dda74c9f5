#include "core/slam/scan_matcher.h"

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <cmath>

#include "core/slam/testing/test_scenes.h"

namespace sonarfleet::slam {
namespace {

using geometry::Pose2;
using testing::Endpoints;
using testing::ScanAt;
using testing::TestLaser;

constexpr double kDeg = M_PI / 180.0;

double TranslationError(const Pose2& a, const Pose2& b) { return std::hypot(a.x - b.x, a.y - b.y); }
double RotationErrorDeg(const Pose2& a, const Pose2& b) {
  return std::abs(geometry::NormalizeAngle(a.theta - b.theta)) / kDeg;
}

// Map from nine scans taken around the feature room (a map seen a few times, as after the
// first metres of a run: free cells are passed by several rays).
MultiResolutionGrid RoomMap(const sensors::RangeScene& scene, std::mt19937_64& rng) {
  MultiResolutionGrid map;
  for (const Pose2& p : {Pose2(0, 0, 0), Pose2(-2.5, 0.5, 1.0), Pose2(2.5, -1.5, -2.0), Pose2(3.5, 2.5, 0.5),
                         Pose2(-3.5, -2.5, 2.5), Pose2(0.5, -3.0, -1.0), Pose2(-1.0, 2.0, 3.0), Pose2(3.0, 0.0, 1.5),
                         Pose2(-4.0, 0.5, -0.5)})
    map.Integrate(p, Eigen::Vector2d::Zero(), Endpoints(ScanAt(scene, p, TestLaser(), rng)));
  return map;
}

// The keyframed-log case: the prior is 0.4 m and 28 degrees off. The result is within the
// 1 cm laser noise and a 5 cm grid's interpolation error (a fraction of a cell). (In this
// simple room Gauss-Newton alone also gets there from its 0.4 m coarse level; on the real
// logs it does not: docs/slam.md.)
TEST(ScanMatcher, WideSearchRecoversALargeOffset) {
  const auto scene = testing::SceneWithWalls(testing::FeatureRoomWalls());
  std::mt19937_64 rng(7);
  const MultiResolutionGrid map = RoomMap(scene, rng);
  const Pose2 truth(0.6, -0.4, 0.35);
  const auto points = Endpoints(ScanAt(scene, truth, TestLaser(), rng));
  const Pose2 prior = truth * Pose2(-0.3, 0.25, -28 * kDeg);

  const ScanMatch m = ScanMatcher().Match(map, points, prior);
  EXPECT_LT(TranslationError(m.pose, truth), 0.02);
  EXPECT_LT(RotationErrorDeg(m.pose, truth), 0.3);
  EXPECT_TRUE(m.converged);
  EXPECT_FALSE(m.degenerate);
  EXPECT_FALSE(m.poor);
  EXPECT_GT(m.score, 0.6);
}

// A small offset needs no search: Gauss-Newton converges by tolerance, in far fewer
// iterations than the limit.
TEST(ScanMatcher, GaussNewtonConvergesByTolerance) {
  const auto scene = testing::SceneWithWalls(testing::FeatureRoomWalls());
  std::mt19937_64 rng(8);
  const MultiResolutionGrid map = RoomMap(scene, rng);
  const Pose2 truth(-0.3, 0.2, -0.2);
  const auto points = Endpoints(ScanAt(scene, truth, TestLaser(), rng));
  ScanMatcherOptions o;
  o.search_linear_window_m = o.search_angular_window_rad = 0;
  const ScanMatch m = ScanMatcher(o).Match(map, points, truth * Pose2(0.04, -0.03, 1.5 * kDeg));
  EXPECT_TRUE(m.converged);
  EXPECT_LT(m.iterations, 3 * o.max_iterations_per_level / 2);
  EXPECT_LT(TranslationError(m.pose, truth), 0.02);
  EXPECT_LT(RotationErrorDeg(m.pose, truth), 0.3);
}

// Seed 001's failure case: in a featureless corridor the map does not constrain the
// position along it. The matcher must flag it, and its covariance must be widest along x.
TEST(ScanMatcher, FeaturelessCorridorIsDegenerate) {
  const auto scene = testing::SceneWithWalls(testing::CorridorWalls());
  std::mt19937_64 rng(9);
  const auto laser = TestLaser(4.0);  // short range: the corridor's ends are out of sight
  MultiResolutionGrid map;
  map.Integrate(Pose2(), Eigen::Vector2d::Zero(), Endpoints(ScanAt(scene, Pose2(), laser, rng)));
  const Pose2 truth(0.3, 0.05, 0.02);
  const ScanMatch m = ScanMatcher().Match(map, Endpoints(ScanAt(scene, truth, laser, rng)), Pose2(0.25, 0, 0));
  EXPECT_TRUE(m.degenerate) << "eigenvalue ratio " << m.eigenvalue_ratio;
  EXPECT_LT(m.eigenvalue_ratio, ScanMatcherOptions().degenerate_eigenvalue_ratio);
  EXPECT_GT(m.covariance(0, 0), 10 * m.covariance(1, 1));
  EXPECT_LT(std::abs(m.pose.y - truth.y), 0.02) << "across the corridor the pose is still measured";
  // The weak prior keeps the unconstrained x near the prior instead of drifting away.
  EXPECT_LT(std::abs(m.pose.x - 0.25), ScanMatcherOptions().search_linear_window_m + 0.01);

  // The same matcher in the feature room is not degenerate, with a small covariance.
  const auto room = testing::SceneWithWalls(testing::FeatureRoomWalls());
  const MultiResolutionGrid room_map = RoomMap(room, rng);
  const ScanMatch r = ScanMatcher().Match(room_map, Endpoints(ScanAt(room, Pose2(), TestLaser(), rng)), Pose2());
  EXPECT_FALSE(r.degenerate) << r.eigenvalue_ratio;
  EXPECT_GT(r.eigenvalue_ratio, 0.1);
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(r.covariance);
  EXPECT_GT(eig.eigenvalues()(0), 0.0) << "covariance must be positive definite";
  EXPECT_LT(std::sqrt(r.covariance(0, 0)), 0.02);
}

// A scan of another room does not fit the map: the mean occupancy at its endpoints is low.
TEST(ScanMatcher, ScanOfAnotherPlaceIsAPoorMatch) {
  const auto room = testing::SceneWithWalls(testing::FeatureRoomWalls());
  std::mt19937_64 rng(10);
  const MultiResolutionGrid map = RoomMap(room, rng);
  const auto other = testing::SceneWithWalls({testing::Wall(-1.5, -20, -1.5, 20), testing::Wall(2.5, -20, 2.5, 20),
                                             testing::Wall(-20, 1.2, 20, 1.2)});
  const ScanMatch m = ScanMatcher().Match(map, Endpoints(ScanAt(other, Pose2(), TestLaser(), rng)), Pose2());
  EXPECT_TRUE(m.poor) << "score " << m.score;
  EXPECT_LT(m.score, ScanMatcherOptions().poor_match_score);
}

TEST(ScanMatcher, NoPointsIsDegenerateAndKeepsThePrior) {
  const MultiResolutionGrid map;
  const ScanMatch m = ScanMatcher().Match(map, {}, Pose2(1, 2, 3));
  EXPECT_TRUE(m.degenerate);
  EXPECT_TRUE(m.poor);
  EXPECT_DOUBLE_EQ(m.pose.x, 1.0);
}

}  // namespace
}  // namespace sonarfleet::slam
