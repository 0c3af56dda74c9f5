#include "core/navigation/navigator.h"

#include <gtest/gtest.h>

#include "core/common/testing/test_grids.h"
#include "core/io/robot_model_io.h"

namespace sonarfleet::navigation {
namespace {

// The navigator on a reserved route (traffic), with a perfect estimate and a robot that
// does exactly what it is told (unicycle integration); no sonar echoes.
class NavigatorRoute : public ::testing::Test {
 protected:
  void SetUp() override {
    auto model = io::LoadRobotModel(std::string(SONARFLEET_SOURCE_DIR) + "/config/robots/default.yaml");
    ASSERT_TRUE(model.ok()) << model.error();
    model_ = *model;
    nav_ = std::make_unique<Navigator>(testing_support::TwoRoomsAndACorridor(), model_, NavigatorOptions{}, 1);
    Goal goal;
    goal.id = "east";
    goal.pose = {8.75, 1.5, 0.0};
    goal.xy_tolerance_m = 0.15;
    ASSERT_EQ(nav_->SetGoal(goal), NavFailure::kNone);
  }
  // Runs for up to `seconds`; returns the last state (max_x_m_: the farthest east it got).
  NavState Run(double seconds) {
    NavState state = NavState::kIdle;
    for (int i = 0; i < static_cast<int>(seconds / 0.05); ++i) {
      localization::MclEstimate est;
      est.pose = pose_;
      est.state = localization::MclState::kLocalized;
      const NavOutput out = nav_->Step(utime_, est, twist_, 0.05);
      state = out.state;
      if (state == NavState::kFailed) ADD_FAILURE() << out.detail << " at " << pose_.x << ", " << pose_.y;
      if (state == NavState::kArrived || state == NavState::kFailed) break;
      twist_ = out.twist;
      pose_ = kinematics::IntegrateArc(pose_, twist_.v_mps * 0.05, twist_.omega_radps * 0.05);
      utime_ += 50'000;
      sensors::OdometryMeasurement odometry;  // perfect odometry (the stuck detector watches it)
      odometry.utime = utime_;
      odometry.pose = pose_;
      odometry.v_mps = twist_.v_mps;
      odometry.omega_radps = twist_.omega_radps;
      nav_->OnOdometry(odometry);
      max_x_m_ = std::max(max_x_m_, pose_.x);
      min_y_m_ = std::min(min_y_m_, pose_.y);
    }
    return state;
  }
  robot::RobotModel model_;
  std::unique_ptr<Navigator> nav_;
  geometry::Pose2 pose_{1.25, 0.6, 0.0};
  kinematics::Twist twist_;
  int64_t utime_ = 1'000'000;
  double max_x_m_ = 0, min_y_m_ = 10;
};

TEST_F(NavigatorRoute, WaitsAtTheEndOfTheAllowedRouteThenGoesOn) {
  // Allowed up to the corridor's mouth only, by a detour through (1.25, 2.25).
  const std::vector<Eigen::Vector2d> via = {{1.25, 2.25}, {2.25, 2.25}, {3.25, 1.75}, {3.75, 1.5}};
  nav_->SetRoute({via[0], via[1], via[2], via[3]}, true);
  EXPECT_EQ(Run(40), NavState::kFollowing);
  EXPECT_TRUE(nav_->holding());
  EXPECT_LT((pose_.translation() - via.back()).norm(), 0.2) << "waits at the last allowed waypoint";
  EXPECT_LT(max_x_m_, 3.75 + 0.2) << "never entered the corridor";
  EXPECT_GT(pose_.y, 1.0);
  for (const auto& p : nav_->path()) EXPECT_GT(p.y, 0.3) << "the path keeps off the south wall";
  // Held: it stays there.
  const geometry::Pose2 waiting = pose_;
  EXPECT_EQ(Run(10), NavState::kFollowing);
  EXPECT_LT((pose_.translation() - waiting.translation()).norm(), 0.02);
  // Released: through the corridor to the goal.
  nav_->SetRoute({{4.25, 1.5}, {5.25, 1.5}, {6.25, 1.5}}, false);
  EXPECT_EQ(Run(60), NavState::kArrived);
  EXPECT_LT((pose_.translation() - Eigen::Vector2d(8.75, 1.5)).norm(), 0.2);
  EXPECT_FALSE(nav_->holding());
}

// With the task's 0.25 m tolerance the robot stopped 0.2 m short of its hold point, still
// in the way of the node it came from, and the corridor fleet jammed (docs/traffic.md): a
// hold point is reached to route_hold_tolerance_m; the goal keeps its own tolerance.
TEST_F(NavigatorRoute, StopsAtAHoldPointWithinTheHoldToleranceNotTheGoals) {
  Goal goal;
  goal.id = "loose";
  goal.pose = {8.75, 1.5, 0.0};
  goal.xy_tolerance_m = 0.25;
  ASSERT_EQ(nav_->SetGoal(goal), NavFailure::kNone);
  const Eigen::Vector2d hold(3.25, 0.6);
  nav_->SetRoute({hold}, true);
  EXPECT_EQ(Run(30), NavState::kFollowing);
  EXPECT_TRUE(nav_->holding());
  // route_hold_tolerance_m = 0.1 (the traffic execution counts a robot within
  // TrafficOptions::settled_m = 0.15 of its node as standing there).
  EXPECT_LT((pose_.translation() - hold).norm(), 0.11);
  // Released: on to the goal, arrived within the goal's tolerance (not the hold's).
  nav_->SetRoute({{3.75, 1.5}, {4.25, 1.5}, {5.25, 1.5}, {6.25, 1.5}}, false);
  EXPECT_EQ(Run(60), NavState::kArrived);
  EXPECT_LT((pose_.translation() - goal.pose.translation()).norm(), 0.25 + 0.01);
}

TEST_F(NavigatorRoute, NoAllowedWaypointWaitsWhereItIsAndANewGoalClearsTheRoute) {
  nav_->SetRoute({}, true);
  EXPECT_EQ(Run(5), NavState::kFollowing);
  EXPECT_LT((pose_.translation() - Eigen::Vector2d(1.25, 0.6)).norm(), 0.01);
  EXPECT_TRUE(nav_->has_route());
  Goal goal;
  goal.pose = {2.5, 1.5, 0.0};
  ASSERT_EQ(nav_->SetGoal(goal), NavFailure::kNone);
  EXPECT_FALSE(nav_->has_route()) << "a new goal plans freely until told otherwise";
  EXPECT_EQ(Run(30), NavState::kArrived);
}

}  // namespace
}  // namespace sonarfleet::navigation
