#include "core/navigation/navigator.h"

#include <gtest/gtest.h>

#include <functional>

#include "core/common/testing/test_grids.h"
#include "core/io/robot_model_io.h"
#include "core/sensors/range_scene.h"
#include "core/sensors/sonar_model.h"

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
      if (move_discs_) scene_->SetDiscs(move_discs_((utime_ - 1'000'000) * 1e-6));
      if (scene_) nav_->OnSonar(Scan());
      localization::MclEstimate est;
      est.pose = pose_;
      est.state = localization::MclState::kLocalized;
      const NavOutput out = nav_->Step(utime_, est, twist_, 0.05);
      state = out.state;
      if (state == NavState::kStuck && first_stuck_s_ < 0) first_stuck_s_ = (utime_ - 1'000'000) * 1e-6;
      if (state == NavState::kFailed) {
        failure_ = out.failure;
        detail_ = out.detail;
        if (!expect_failure_) ADD_FAILURE() << out.detail << " at " << pose_.x << ", " << pose_.y;
      }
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
      if (scene_)
        for (const auto& d : scene_->discs())
          min_gap_m_ = std::min(min_gap_m_, (pose_.translation() - d.center).norm() - d.radius_m - model_.radius_m);
      min_y_m_ = std::min(min_y_m_, pose_.y);
    }
    return state;
  }
  // All sonars at once, noise-free, against the map and scene_'s discs (robots the map does
  // not show).
  sensors::SonarScan Scan() const {
    const auto& ring = model_.sonar;
    sensors::SonarScan scan{utime_, {}, ring.model.min_range_m, ring.model.max_range_m, ring.model.half_angle_rad};
    for (const robot::SonarMount& m : ring.mounts) {
      const sensors::SonarEcho e = sensors::ExpectedSonarEcho(*scene_, pose_ * m.pose, ring.model);
      scan.readings.push_back({m.index, e.range_m, e.status, utime_});
    }
    return scan;
  }
  robot::RobotModel model_;
  std::unique_ptr<Navigator> nav_;
  std::unique_ptr<sensors::RangeScene> scene_;  // none: no echoes
  std::function<std::vector<sensors::Disc>(double t_s)> move_discs_;  // scene_'s discs t_s into the test
  double min_gap_m_ = 1e9;  // least distance between the robot's footprint and a disc
  bool expect_failure_ = false;
  NavFailure failure_ = NavFailure::kNone;
  std::string detail_;
  double first_stuck_s_ = -1;  // s into the test the navigator first reported kStuck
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

// Issue 5 item 4: a robot on its route stands behind another robot that does not move (in
// the corridor, no way round). The avoidance commands zero speed, which the stuck detector
// takes for standing on purpose; being held back is timed on its own: after
// max_held_back_s a recovery (kStuck), and after max_stuck_recoveries of them the goal fails
// kStuck, so the agent reports it and the server re-plans or re-dispatches.
TEST_F(NavigatorRoute, ARobotHeldBackByAnotherReportsStuckThenFails) {
  const Eigen::Vector2d other(5.0, 1.5);  // another robot, in the corridor's middle
  scene_ = std::make_unique<sensors::RangeScene>(grid::DistanceField(testing_support::TwoRoomsAndACorridor()),
                                                 std::vector<sensors::Segment>{});
  scene_->SetDiscs({{other, model_.radius_m, 7}});
  nav_->SetRoute({{3.75, 1.5}, {4.25, 1.5}, {5.25, 1.5}, {6.25, 1.5}}, false);
  expect_failure_ = true;
  const NavigatorOptions o;
  // Driving to the corridor takes ~15 s; then held back. Bound: (recoveries + 1) held-back
  // periods plus the recoveries (0.15 m back at 0.1 m/s, 60 deg at 1 rad/s: 2.5 s each).
  const double recovery_s = o.stuck.backup_distance_m / o.stuck.backup_v_mps + o.stuck.rotate_angle_rad / o.stuck.rotate_omega_radps;
  const double bound_s = 30 + (o.max_stuck_recoveries + 1) * o.max_held_back_s + o.max_stuck_recoveries * recovery_s;
  EXPECT_EQ(Run(bound_s), NavState::kFailed);
  EXPECT_EQ(failure_, NavFailure::kStuck) << detail_;
  EXPECT_NE(detail_.find("held back"), std::string::npos) << detail_;
  // It never touched the other robot, and it was stopped in front of it, not far behind.
  EXPECT_GT((pose_.translation() - other).norm(), 2 * model_.radius_m);
  EXPECT_LT((pose_.translation() - other).norm(), 1.5);
  // The first recovery came max_held_back_s after it stopped: not before it got near.
  EXPECT_GT(first_stuck_s_, o.max_held_back_s);
  const double total_s = (utime_ - 1'000'000) * 1e-6;
  EXPECT_GT(total_s - first_stuck_s_, o.max_stuck_recoveries * o.max_held_back_s) << "recoveries before it gave up";
}

// The corridor test's jam (docs/traffic.md, "Held back for good"): r4 crossed r2's way at
// the corridor's east mouth and stepped aside to its node; r2, blocked meanwhile, had
// started going around with r4's echoes remembered where r4 had been, and a go-around ends
// only once the way is clear of what it remembers: it stood "avoiding" at zero speed for
// 850 s, allowed to go, while r3 and r4 waited for it. Held back for max_held_back_s, the
// navigator recovers afresh (avoidance reset) and drives through.
TEST_F(NavigatorRoute, AnotherRobotThatCrossedAheadAndSteppedAsideLeavesNoPhantom) {
  pose_ = {5.0, 1.5, 0.0};
  scene_ = std::make_unique<sensors::RangeScene>(grid::DistanceField(testing_support::TwoRoomsAndACorridor()),
                                                 std::vector<sensors::Segment>{});
  const double r = model_.radius_m;
  move_discs_ = [r](double t) {
    // One waits north of the mouth; the other stands in the way until 8 s, then steps south.
    const Eigen::Vector2d in_the_way(6.5, 1.5), aside(6.4, 0.85);
    const double f = std::clamp((t - 8.0) / 2.0, 0.0, 1.0);
    return std::vector<sensors::Disc>{{{6.4, 2.15}, r, 7}, {in_the_way + f * (aside - in_the_way), r, 8}};
  };
  nav_->SetRoute({{5.5, 1.5}, {6.4, 1.5}, {7.0, 1.5}, {7.6, 1.5}}, false);
  const NavigatorOptions o;
  EXPECT_EQ(Run(60), NavState::kArrived) << "at " << pose_.x << ", " << pose_.y;
  EXPECT_GT(min_gap_m_, 0.0) << "touched another robot";
}

// The same robot, held at a hold point (waiting for traffic on purpose), never reports stuck.
TEST_F(NavigatorRoute, WaitingAtAHoldPointIsNotBeingHeldBack) {
  scene_ = std::make_unique<sensors::RangeScene>(grid::DistanceField(testing_support::TwoRoomsAndACorridor()),
                                                 std::vector<sensors::Segment>{});
  scene_->SetDiscs({{Eigen::Vector2d(4.4, 1.5), model_.radius_m, 7}});  // just inside the corridor
  nav_->SetRoute({{3.25, 1.5}}, true);
  EXPECT_EQ(Run(120), NavState::kFollowing);
  EXPECT_TRUE(nav_->holding());
  EXPECT_LT(first_stuck_s_, 0) << "reported stuck at " << first_stuck_s_ << " s";
}

// Exploring, a converging estimate puts the map's obstacles near it in the stop law (a desk
// corner no cone echoes from); when the estimate is lost (an audit re-seeded the filter at a
// look-alike) those of the last converging one still count for explore_map_memory_s,
// carried along by the odometry. Here the sonars hear nothing and the map has an obstacle
// 0.25 m ahead: the robot stays stopped after the loss, and drives off without the memory.
TEST(NavigatorExplore, TheLastConvergingEstimatesObstaclesCountForAWhileAfterTheLoss) {
  auto model = io::LoadRobotModel(std::string(SONARFLEET_SOURCE_DIR) + "/config/robots/default.yaml");
  ASSERT_TRUE(model.ok()) << model.error();
  grid::OccupancyGrid map = testing_support::WalledRoom(80, 80);
  map.SetProbability(map.geometry().WorldToCell({2.25, 2.0}).x(), map.geometry().WorldToCell({2.25, 2.0}).y(), 0.99);
  auto speed_after_loss = [&](double memory_s) {
    NavigatorOptions options;
    options.explore_map_memory_s = memory_s;
    Navigator nav(map, *model, options, 1);
    sensors::SonarScan silent{0, {}, model->sonar.model.min_range_m, model->sonar.model.max_range_m,
                              model->sonar.model.half_angle_rad};
    localization::MclEstimate est;
    est.pose = {2.0, 2.0, 0.0};
    kinematics::Twist twist;
    double v_converging = 0.0, v_lost = 0.0;
    for (int i = 0; i < 40; ++i) {  // 1 s converging, then 1 s lost (the robot stands: perfect odometry)
      const int64_t utime = 1'000'000 + i * 50'000;
      silent.utime = utime;
      silent.readings.clear();
      for (const robot::SonarMount& m : model->sonar.mounts)
        silent.readings.push_back({m.index, model->sonar.model.max_range_m, sensors::SonarStatus::kNoEcho, utime});
      nav.OnSonar(silent);
      sensors::OdometryMeasurement odometry;
      odometry.utime = utime;
      odometry.pose = est.pose;
      nav.OnOdometry(odometry);
      est.state = i < 20 ? localization::MclState::kConverging : localization::MclState::kLost;
      twist = nav.Step(utime, est, twist, 0.05).twist;
      (i < 20 ? v_converging : v_lost) = std::max(i < 20 ? v_converging : v_lost, twist.v_mps);
      twist = {};  // it does not move: the obstacle stays 0.25 m ahead
    }
    EXPECT_LT(v_converging, 0.01) << "memory " << memory_s << " s: the map's obstacle did not stop it";
    return v_lost;
  };
  EXPECT_LT(speed_after_loss(5.0), 0.01);
  EXPECT_GT(speed_after_loss(0.0), 0.01);
}

}  // namespace
}  // namespace sonarfleet::navigation
