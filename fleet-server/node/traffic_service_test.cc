#include "fleet-server/node/traffic_service.h"

#include <gtest/gtest.h>

#include "core/common/testing/test_grids.h"

namespace sonarfleet::server {
namespace {

constexpr int64_t kS = 1'000'000;

TrafficRobot Robot(const std::string& id, Eigen::Vector2d at, std::optional<Eigen::Vector2d> goal,
                   int64_t since = 0) {
  TrafficRobot r;
  r.robot_id = id;
  r.position = at;
  r.goal = goal;
  r.task_id = goal ? "t-" + id : "";
  r.since_utime = since;
  return r;
}

// Index of the first waypoint the robot may not enter yet (num_waypoints when none).
int FirstBlocked(const robot_directive_t& d) {
  for (int i = 0; i < d.num_waypoints; ++i)
    if (d.reservation_utime[i] == kBlockedUtime) return i;
  return d.num_waypoints;
}

// The tests' positions are laid out on 0.5 m traffic cells.
TrafficServiceOptions HalfMetreCells() {
  TrafficServiceOptions o;
  o.traffic.cell_m = 0.5;
  return o;
}

class TrafficServiceTest : public ::testing::Test {
 protected:
  TrafficServiceTest() : costmap_(testing_support::TwoRoomsAndACorridor()), service_(costmap_, HalfMetreCells()) {}
  robot_directive_t Directive(const std::string& id) {
    robot_directive_t d{};
    service_.Fill(id, &d);
    EXPECT_EQ(d.waypoints.size(), static_cast<size_t>(d.num_waypoints));
    EXPECT_EQ(d.reservation_utime.size(), static_cast<size_t>(d.num_waypoints));
    return d;
  }
  planning::Costmap costmap_;
  TrafficService service_;
};

TEST_F(TrafficServiceTest, HeadOnTheYoungerTaskWaitsOutsideTheCorridorUntilTheOtherHasPassed) {
  std::vector<TrafficRobot> robots = {Robot("a", {1.25, 1.5}, Eigen::Vector2d(8.75, 2.25), 1),
                                      Robot("b", {9.25, 0.6}, Eigen::Vector2d(1.25, 2.25), 2)};
  service_.Update(10 * kS, robots);
  const robot_directive_t a = Directive("a"), b = Directive("b");
  ASSERT_GT(a.num_waypoints, 10);
  EXPECT_EQ(FirstBlocked(a), a.num_waypoints) << "a goes first";
  EXPECT_NEAR(a.waypoints.back().x_m, 8.75, 0.3);
  EXPECT_GT(a.reservation_utime[1], a.reservation_utime[0]) << "planned times grow along the route";
  EXPECT_GE(a.reservation_utime[0], 0);
  EXPECT_EQ(a.reservation_utime[5] - a.reservation_utime[4], static_cast<int64_t>(2.0 * kS))
      << "one step (step_s) between waypoints in a straight line";
  const int blocked = FirstBlocked(b);
  ASSERT_GT(blocked, 0);
  ASSERT_LT(blocked, b.num_waypoints);
  EXPECT_GT(b.waypoints[blocked - 1].x_m, 6.0) << "b waits in its room";
  EXPECT_FALSE(service_.Waiting("a"));
  // a drives its route (reported at every waypoint): b may go on once a is out.
  int64_t t = 10 * kS;
  for (const auto& w : a.waypoints) {
    robots[0].position = {w.x_m, w.y_m};
    service_.Update(t += kS, robots);
  }
  EXPECT_EQ(service_.counters().Get("replans"), 1) << "following the plan needs no re-plan";
  EXPECT_EQ(FirstBlocked(Directive("b")), Directive("b").num_waypoints);
}

// Issue 5 item 3: a wait cycle is detected and broken. Head-on as above; a, allowed
// through, stops short of the east mouth, its avoidance holding it back from b, who waits
// for a to pass: each waits for the other. After deadlock_s with no one moving it is a
// deadlock: counted, and the plan made again with the younger task (b) planned last.
TEST_F(TrafficServiceTest, AWaitCycleIsADeadlockBrokenByAReplanWithTheYoungerLast) {
  std::vector<TrafficRobot> robots = {Robot("a", {1.25, 1.5}, Eigen::Vector2d(8.75, 2.25), 1),
                                      Robot("b", {9.25, 0.6}, Eigen::Vector2d(1.25, 2.25), 2)};
  int64_t t = 10 * kS;
  service_.Update(t, robots);
  const robot_directive_t a = Directive("a"), b = Directive("b");
  const int blocked = FirstBlocked(b);
  ASSERT_GT(blocked, 0);
  const Eigen::Vector2d b_waits(b.waypoints[blocked - 1].x_m, b.waypoints[blocked - 1].y_m);
  robots[1].position = b_waits;
  // a along its route up to the first waypoint within 1.1 m of b (two cells: 1.0 m).
  for (const auto& w : a.waypoints) {
    robots[0].position = {w.x_m, w.y_m};
    service_.Update(t += kS, robots);
    if ((robots[0].position - b_waits).norm() < 1.1) break;
  }
  ASSERT_LT((robots[0].position - b_waits).norm(), 1.1);
  ASSERT_FALSE(service_.Waiting("a"));
  ASSERT_TRUE(service_.Waiting("b"));
  const int64_t replans = service_.counters().Get("replans");
  // Not held back: b waits for a, a for nobody: no cycle, however long.
  for (int i = 0; i < 30; ++i) service_.Update(t += kS, robots);
  EXPECT_EQ(service_.counters().Get("deadlocks"), 0);
  // Held back (avoiding): the cycle a -> b -> a, a deadlock after deadlock_s.
  robots[0].held_back = true;
  const int64_t since = t;
  while (service_.counters().Get("deadlocks") == 0 && t < since + 60 * kS) service_.Update(t += kS, robots);
  EXPECT_EQ(service_.counters().Get("deadlocks"), 1);
  EXPECT_NEAR((t - since) * 1e-6, TrafficServiceOptions{}.deadlock_s, 1.0 + 1e-9);
  EXPECT_EQ(service_.last_deadlock().rfind("a -> b -> a for 1", 0), 0) << service_.last_deadlock();
  EXPECT_NE(service_.last_deadlock().find("b planned last"), std::string::npos) << service_.last_deadlock();
  EXPECT_GT(service_.counters().Get("replans"), replans) << "broken by a re-plan";
  // Still standing as they were, and a still held back: the new plan has them in the same
  // cycle, and the second time the other one is planned last.
  for (int i = 0; i < 20; ++i) service_.Update(t += kS, robots);
  EXPECT_EQ(service_.counters().Get("deadlocks"), 2);
  EXPECT_NE(service_.last_deadlock().find("a planned last"), std::string::npos) << service_.last_deadlock();
  // a moves on (its recovery, a new route): the watch starts again, no second deadlock.
  robots[0].position += Eigen::Vector2d(-0.6, 0.0);
  const int64_t deadlocks = service_.counters().Get("deadlocks");
  service_.Update(t += kS, robots);
  for (int i = 0; i < 10; ++i) service_.Update(t += kS, robots);
  EXPECT_EQ(service_.counters().Get("deadlocks"), deadlocks);
}

TEST_F(TrafficServiceTest, ReplansWhenAGoalChangesOrARobotLeavesItsRoute) {
  std::vector<TrafficRobot> robots = {Robot("a", {1.25, 1.5}, Eigen::Vector2d(8.75, 2.25))};
  service_.Update(0, robots);
  EXPECT_EQ(service_.counters().Get("replans"), 1);
  service_.Update(kS, robots);
  EXPECT_EQ(service_.counters().Get("replans"), 1) << "nothing changed";
  robots[0].goal = Eigen::Vector2d(2.25, 2.25);
  service_.Update(2 * kS, robots);
  EXPECT_EQ(service_.counters().Get("replans"), 2) << "a new goal";
  robots[0].position = {3.25, 0.6};  // pushed 1 m off its route
  service_.Update(3 * kS, robots);
  EXPECT_EQ(service_.counters().Get("replans"), 2) << "not sooner than min_replan_interval_s";
  service_.Update(5 * kS, robots);
  EXPECT_EQ(service_.counters().Get("replans"), 3);
  EXPECT_EQ(service_.counters().Get("replans_deviation"), 1);
  robots[0].goal.reset();
  service_.Update(6 * kS, robots);
  EXPECT_EQ(Directive("a").num_waypoints, 0) << "idle: no route";
}

TEST_F(TrafficServiceTest, AnIdleRobotOnTheGoalGetsARouteOutOfTheWay) {
  const std::vector<TrafficRobot> robots = {Robot("a", {1.25, 1.5}, Eigen::Vector2d(8.75, 1.75)),
                                            Robot("parked", {8.75, 1.75}, std::nullopt)};
  service_.Update(0, robots);
  EXPECT_EQ(service_.OutcomeOf("parked"), fleet::PlanOutcome::kYielding);
  const robot_directive_t p = Directive("parked");
  ASSERT_GT(p.num_waypoints, 0);
  EXPECT_GT((Eigen::Vector2d(p.waypoints.back().x_m, p.waypoints.back().y_m) - Eigen::Vector2d(8.75, 1.75)).norm(),
            0.45);
  EXPECT_EQ(service_.counters().Get("yields"), 1);
}

TEST_F(TrafficServiceTest, ARobotWithoutAPlanHoldsAtItsNode) {
  planning::Costmap split(testing_support::RectRooms(10, 3, {{0.1, 0.1, 4, 2.9}, {6, 0.1, 9.9, 2.9}}));
  TrafficService service(split, HalfMetreCells());
  const Eigen::Vector2d at(1.4, 1.1);  // off its node's centre
  service.Update(0, {Robot("a", at, Eigen::Vector2d(8.75, 1.5))});
  EXPECT_EQ(service.OutcomeOf("a"), fleet::PlanOutcome::kHolding);
  EXPECT_TRUE(service.Waiting("a"));
  robot_directive_t d{};
  service.Fill("a", &d);
  // Its node (allowed), then nothing more: it waits there, where the plan has it.
  ASSERT_EQ(d.num_waypoints, 2);
  const Eigen::Vector2d node = service.graph().Position(service.graph().NodeAt(at));
  EXPECT_NEAR(d.waypoints[0].x_m, node.x(), 1e-9);
  EXPECT_NEAR(d.waypoints[0].y_m, node.y(), 1e-9);
  EXPECT_GT((node - at).norm(), 0.1);
  EXPECT_EQ(d.reservation_utime[0], 0);
  EXPECT_EQ(d.reservation_utime[1], kBlockedUtime);
}

// A robot that may not go on waits at the node it is in, not wherever it stopped: after a
// re-plan that is the plan's start (a robot that was driving when the new plan withdrew its
// permission goes back there), later the waypoint it entered last. The corridor test's
// contacts came from a robot that drove on (docs/traffic.md).
TEST_F(TrafficServiceTest, ARobotThatMustWaitIsSentToItsNode) {
  // b is planned second and stands at the corridor's east mouth: it has to go back into
  // its room and wait there while a comes through.
  const Eigen::Vector2d b_at(6.4, 1.4);
  std::vector<TrafficRobot> robots = {Robot("a", {3.25, 1.5}, Eigen::Vector2d(8.75, 2.25), 1),
                                      Robot("b", b_at, Eigen::Vector2d(1.25, 2.25), 2)};
  service_.Update(10 * kS, robots);
  robot_directive_t b = Directive("b");
  ASSERT_GT(b.num_waypoints, 2);
  const int blocked = FirstBlocked(b);
  ASSERT_LT(blocked, b.num_waypoints);
  // b drives its allowed waypoints (if any) and must then wait at the last one.
  int64_t t = 10 * kS;
  for (int k = 0; k < blocked; ++k) {
    robots[1].position = {b.waypoints[k].x_m, b.waypoints[k].y_m};
    service_.Update(t += kS / 10, robots);
  }
  const Eigen::Vector2d wait_at = blocked > 0 ? Eigen::Vector2d(b.waypoints[blocked - 1].x_m, b.waypoints[blocked - 1].y_m)
                                              : service_.graph().Position(service_.graph().NodeAt(b_at));
  robots[1].position = wait_at + Eigen::Vector2d(0.1, 0.1);  // stopped near it
  service_.Update(t += kS / 10, robots);
  ASSERT_TRUE(service_.Waiting("b"));
  b = Directive("b");
  ASSERT_GE(b.num_waypoints, 2);
  EXPECT_NEAR(b.waypoints[0].x_m, wait_at.x(), 1e-9);
  EXPECT_NEAR(b.waypoints[0].y_m, wait_at.y(), 1e-9);
  EXPECT_EQ(b.reservation_utime[0], 0) << "its node: allowed";
  EXPECT_EQ(b.reservation_utime[1], kBlockedUtime) << "then the one it waits for";
}

TEST(TrafficServiceOff, FillsNothing) {
  planning::Costmap costmap(testing_support::TwoRoomsAndACorridor());
  TrafficServiceOptions o = HalfMetreCells();
  o.enabled = false;
  TrafficService service(costmap, o);
  service.Update(0, {Robot("a", {1.25, 1.5}, Eigen::Vector2d(8.75, 1.5))});
  robot_directive_t d{};
  service.Fill("a", &d);
  EXPECT_EQ(d.num_waypoints, 0);
}

}  // namespace
}  // namespace sonarfleet::server
