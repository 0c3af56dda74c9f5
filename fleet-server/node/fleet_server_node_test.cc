#include "fleet-server/node/fleet_server_node.h"

#include <gtest/gtest.h>

#include <cmath>
#include <sonarfleet/robot_directive_t.hpp>
#include <sonarfleet/robot_status_t.hpp>
#include <sonarfleet/task_status_t.hpp>
#include <sonarfleet/task_t.hpp>

#include "core/bridge/channels.h"
#include "core/common/testing/scratch_dir.h"
#include "core/io/map_io.h"

namespace sonarfleet::server {
namespace {

namespace ch = bridge::channels;
constexpr int64_t kS = 1'000'000;

struct Listener {
  std::map<std::string, robot_directive_t> directive;
  std::map<std::string, task_status_t> task;
  void OnDirective(const lcm::ReceiveBuffer*, const std::string& c, const robot_directive_t* d) { directive[c] = *d; }
  void OnTask(const lcm::ReceiveBuffer*, const std::string&, const task_status_t* s) { task[s->task_id] = *s; }
};

class FleetServerTest : public ::testing::Test {
 protected:
  void SetUp() override {
    auto map = io::LoadRosMap(std::string(SONARFLEET_SOURCE_DIR) + "/maps/classroom.yaml");
    ASSERT_TRUE(map.ok()) << map.error();
    map_ = map->grid;
    ASSERT_TRUE(options_.keys.Add({1, security::KeyRole::kServer, security::RandomSecret()}));
    ASSERT_TRUE(options_.keys.Add({2, security::KeyRole::kOperator, security::RandomSecret()}));
    lcm_.subscribe(ch::RobotRegex(ch::kind::kDirective), &Listener::OnDirective, &heard_);
    lcm_.subscribe(ch::kTaskStatus, &Listener::OnTask, &heard_);
  }
  void Drain() {
    while (lcm_.handleTimeout(0) > 0) {
    }
  }
  void Report(const std::string& id, double x, double y, int64_t utime, const std::string& task = "",
              int8_t nav = robot_status_t::NAV_IDLE, int8_t error = robot_status_t::ERROR_NONE) {
    robot_status_t s{};
    s.utime = utime;
    s.robot_id = id;
    s.pose.x_m = x;
    s.pose.y_m = y;
    s.localization_state = robot_status_t::LOC_LOCALIZED;
    s.navigation_state = nav;
    s.task_id = task;
    s.error_code = error;
    if (error != robot_status_t::ERROR_NONE) s.error_detail = "failed";
    s.num_counters = 0;
    lcm_.publish(ch::Status(id), &s);
  }
  task_t Task(const std::string& id, double x, double y, int64_t utime) {
    task_t t{};
    t.utime = utime;
    t.task_id = id;
    t.target.x_m = x;
    t.target.y_m = y;
    t.tolerance_xy_m = 0.25;
    t.tolerance_theta_rad = -1;
    bridge::Sign(&t, *options_.keys.Find(2), ++seq_, utime);
    return t;
  }
  // r0 at (2, 2) and r1 at (9, 2) report, `tasks` are submitted, the server ticks at t.
  void TwoRobotsAndTasks(FleetServerNode* server, int64_t t, const std::vector<task_t>& tasks) {
    ASSERT_TRUE(Free(2.0, 2.0) && Free(9.0, 2.0));
    Report("r0", 2.0, 2.0, t);
    Report("r1", 9.0, 2.0, t);
    for (const task_t& task : tasks) lcm_.publish(ch::kTaskSubmit, &task);
    Drain();
    server->Tick(t);
    Drain();
  }
  // A free spot of the classroom map near (x, y).
  bool Free(double x, double y) {
    const auto c = map_.geometry().WorldToCell({x, y});
    return map_.geometry().Contains(c) && map_.Probability(c.x(), c.y()) < 0.2;
  }

  lcm::LCM lcm_{"memq://"};
  grid::OccupancyGrid map_;
  FleetServerOptions options_;
  Listener heard_;
  int64_t seq_ = 0;
};

TEST_F(FleetServerTest, AssignsByPathCostFinishesAndRedispatchesWhenARobotGoesSilent) {
  FleetServerNode server(lcm_, map_, nullptr, options_, 1000);
  int64_t t = 10 * kS;
  TwoRobotsAndTasks(&server, t, {Task("near-r1", 8.5, 2.0, t), Task("near-r0", 2.5, 2.0, t)});
  ASSERT_EQ(server.tasks().tasks().size(), 2u);
  EXPECT_EQ(server.tasks().Find("near-r1")->robot_id, "r1");
  EXPECT_EQ(server.tasks().Find("near-r0")->robot_id, "r0");
  // Directives are signed by the server and verify.
  ASSERT_TRUE(heard_.directive.count("DIRECTIVE_r1"));
  const auto& d = heard_.directive["DIRECTIVE_r1"];
  EXPECT_EQ(d.mode, robot_directive_t::MODE_RUN);
  EXPECT_EQ(d.task.task_id, "near-r1");
  EXPECT_EQ(bridge::CheckSignature(d, options_.keys, security::KeyRole::kServer), security::AuthVerdict::kOk);

  // r0 arrives; r1 works on its task, then goes silent.
  t += kS;
  Report("r0", 2.5, 2.0, t, "near-r0", robot_status_t::NAV_ARRIVED);
  Report("r1", 8.8, 2.0, t, "near-r1", robot_status_t::NAV_FOLLOWING);
  Drain();
  server.Tick(t);
  Drain();
  EXPECT_EQ(server.tasks().Find("near-r0")->state, fleet::TaskState::kDone);
  EXPECT_EQ(heard_.task["near-r0"].state, task_status_t::TASK_SUCCEEDED);
  EXPECT_EQ(server.tasks().Find("near-r1")->state, fleet::TaskState::kActive);
  for (int k = 1; k <= 6; ++k) {  // only r0 keeps reporting
    t += kS / 2;
    Report("r0", 2.5, 2.0, t, "near-r0", robot_status_t::NAV_ARRIVED);
    Drain();
    server.Tick(t);
    Drain();
  }
  const auto* moved = server.tasks().Find("near-r1");
  EXPECT_EQ(moved->robot_id, "r0") << "re-dispatched to the robot still reporting";
  EXPECT_EQ(moved->attempts, 2);
  EXPECT_GE(server.events().Get("robot_silent"), 1);
  EXPECT_EQ(heard_.directive["DIRECTIVE_r0"].task.task_id, "near-r1");
}

// A robot that failed a task keeps reporting the failure until an idle directive clears it
// (it ignores repeats of the task meanwhile), so the server re-queues the task and does not
// hand it straight back to that robot: it sends it idle first and retries it after.
TEST_F(FleetServerTest, AFailedTaskGoesBackToItsOnlyRobotOnlyAfterAnIdleDirective) {
  FleetServerNode server(lcm_, map_, nullptr, options_, 1000);
  int64_t t = 10 * kS;
  ASSERT_TRUE(Free(2.0, 2.0));
  Report("r0", 2.0, 2.0, t);
  const task_t far = Task("far", 8.5, 2.0, t);
  lcm_.publish(ch::kTaskSubmit, &far);
  Drain();
  server.Tick(t);
  Drain();
  ASSERT_EQ(server.tasks().Find("far")->robot_id, "r0");
  auto fail = [&](int64_t utime) {
    Report("r0", 2.0, 2.0, utime, "far", robot_status_t::NAV_STUCK, robot_status_t::ERROR_PLAN_FAILED);
    Drain();
    server.Tick(utime);
    Drain();
  };
  for (int k = 0; k < 4; ++k) fail(t += kS / 2);
  const auto* task = server.tasks().Find("far");
  EXPECT_EQ(task->state, fleet::TaskState::kQueued) << "not assigned back while r0 still reports the failure";
  EXPECT_EQ(task->attempts, 1);
  EXPECT_EQ(heard_.directive["DIRECTIVE_r0"].mode, robot_directive_t::MODE_IDLE);
  t += kS / 2;
  Report("r0", 2.0, 2.0, t);  // the idle directive cleared it
  Drain();
  server.Tick(t);
  Drain();
  EXPECT_EQ(server.tasks().Find("far")->robot_id, "r0") << "retried by the only robot";
  EXPECT_EQ(server.tasks().Find("far")->attempts, 2);
}

// Traffic: every directive of a robot with a task carries its reserved route (waypoints
// with reservation times), ending near its target; an idle robot's carries none.
TEST_F(FleetServerTest, DirectivesCarryTheReservedRoute) {
  FleetServerNode server(lcm_, map_, nullptr, options_, 1000);
  const int64_t t = 10 * kS;
  TwoRobotsAndTasks(&server, t, {Task("across", 8.5, 6.2, t)});
  const std::string busy = server.tasks().Find("across")->robot_id;
  const std::string idle = busy == "r0" ? "r1" : "r0";
  const auto& d = heard_.directive["DIRECTIVE_" + busy];
  ASSERT_GT(d.num_waypoints, 3);
  ASSERT_EQ(d.reservation_utime.size(), static_cast<size_t>(d.num_waypoints));
  const Eigen::Vector2d last(d.waypoints.back().x_m, d.waypoints.back().y_m);
  EXPECT_LT((last - Eigen::Vector2d(8.5, 6.2)).norm(), 0.5) << "the route ends at the target's traffic cell";
  for (int i = 1; i < d.num_waypoints; ++i) {
    const Eigen::Vector2d a(d.waypoints[i - 1].x_m, d.waypoints[i - 1].y_m), b(d.waypoints[i].x_m, d.waypoints[i].y_m);
    EXPECT_LT((b - a).norm(), 0.75) << "neighbouring cells";
    EXPECT_LE(d.reservation_utime[i - 1], d.reservation_utime[i]);
  }
  EXPECT_EQ(heard_.directive["DIRECTIVE_" + idle].num_waypoints, 0);
  EXPECT_EQ(bridge::CheckSignature(d, options_.keys, security::KeyRole::kServer), security::AuthVerdict::kOk);
  EXPECT_EQ(server.events().Get("traffic_replans"), 1);
}

// Traffic: a robot with another localized one near and ahead of it is capped in its
// directive (max_v_mps); the one ahead, driving away, and robots far apart are not.
TEST_F(FleetServerTest, DirectivesCapTheSpeedNearAnotherRobotAhead) {
  FleetServerNode server(lcm_, map_, nullptr, options_, 1000);
  int64_t t = 10 * kS;
  ASSERT_TRUE(Free(2.0, 2.0) && Free(2.8, 2.0) && Free(9.0, 2.0));
  Report("r0", 2.0, 2.0, t);  // both facing +x: r1 is 0.8 m ahead of r0
  Report("r1", 2.8, 2.0, t);
  Drain();
  server.Tick(t);
  Drain();
  EXPECT_DOUBLE_EQ(heard_.directive["DIRECTIVE_r0"].max_v_mps, options_.proximity_speed.max_v_mps);
  EXPECT_EQ(heard_.directive["DIRECTIVE_r1"].max_v_mps, 0.0) << "r0 is behind it";
  t += kS;
  Report("r1", 9.0, 2.0, t);
  Drain();
  server.Tick(t);
  Drain();
  EXPECT_EQ(heard_.directive["DIRECTIVE_r0"].max_v_mps, 0.0) << "far apart: no cap";
}

// A robot that says it has no calibration (fleet-agent --require-calibration) is given no
// task; a task assigned to it before it said so goes back to the queue at once.
TEST_F(FleetServerTest, ARobotWithoutCalibrationGetsNoTask) {
  FleetServerNode server(lcm_, map_, nullptr, options_, 1000);
  int64_t t = 10 * kS;
  TwoRobotsAndTasks(&server, t, {Task("near-r0", 2.5, 2.0, t)});
  ASSERT_EQ(server.tasks().Find("near-r0")->robot_id, "r0");
  t += kS;
  Report("r0", 2.0, 2.0, t, "", robot_status_t::NAV_IDLE, robot_status_t::ERROR_NO_CALIBRATION);
  Report("r1", 9.0, 2.0, t);
  Drain();
  server.Tick(t);
  Drain();
  EXPECT_EQ(server.events().Get("robot_no_calibration"), 1);
  t += kS;
  server.Tick(t);
  Drain();
  EXPECT_EQ(server.tasks().Find("near-r0")->robot_id, "r1") << "the calibrated robot, though farther";
}

// Started before the simulator, the server ticks on the wall clock, then follows SIM_CLOCK
// (far smaller): it must keep publishing directives on the new clock.
TEST_F(FleetServerTest, KeepsPublishingDirectivesWhenTheClockSwitchesToSimTime) {
  FleetServerNode server(lcm_, map_, nullptr, options_, 1000);
  ASSERT_TRUE(Free(2.0, 2.0));
  const int64_t wall = 1'700'000'000 * kS;
  Report("r0", 2.0, 2.0, wall);
  Drain();
  server.Tick(wall);
  Drain();
  ASSERT_TRUE(heard_.directive.count("DIRECTIVE_r0"));
  heard_.directive.clear();
  int64_t t = 2 * kS;  // sim time from now on
  for (int k = 0; k < 4; ++k, t += kS / 4) {
    if (k == 1) {  // signed in sim time, once the server follows it
      auto task = Task("after-switch", 2.5, 2.0, t);
      lcm_.publish(ch::kTaskSubmit, &task);
    }
    Report("r0", 2.0, 2.0, t);
    Drain();
    server.Tick(t);
    Drain();
  }
  ASSERT_TRUE(heard_.directive.count("DIRECTIVE_r0")) << "no directive after the clock went back";
  EXPECT_EQ(heard_.directive["DIRECTIVE_r0"].task.task_id, "after-switch");
  EXPECT_LE(heard_.directive["DIRECTIVE_r0"].utime, t) << "stamped with sim time";
  EXPECT_EQ(heard_.task["after-switch"].state, task_status_t::TASK_ASSIGNED);
}

// A robot that works on its task but gets no closer (jammed) loses it after the timeout;
// one that keeps closing in keeps it.
TEST_F(FleetServerTest, RequeuesAnActiveTaskThatMakesNoProgress) {
  options_.no_progress_timeout_s = 10.0;
  FleetServerNode server(lcm_, map_, nullptr, options_, 1000);
  ASSERT_TRUE(Free(2.0, 2.0) && Free(5.0, 2.0) && Free(9.0, 2.0));
  int64_t t = 10 * kS;
  Report("r0", 2.0, 2.0, t);
  auto task = Task("far", 9.0, 2.0, t);
  lcm_.publish(ch::kTaskSubmit, &task);
  Drain();
  server.Tick(t);
  ASSERT_EQ(server.tasks().Find("far")->robot_id, "r0");
  double x = 2.0;
  for (int k = 0; k < 12; ++k) {  // 12 s closing in at 0.1 m/s: progress
    t += kS;
    x += 0.1;
    Report("r0", x, 2.0, t, "far", robot_status_t::NAV_FOLLOWING);
    Drain();
    server.Tick(t);
  }
  EXPECT_EQ(server.tasks().Find("far")->state, fleet::TaskState::kActive);
  EXPECT_EQ(server.events().Get("tasks_no_progress"), 0);
  for (int k = 0; k < 12; ++k) {  // then stuck in place for 12 s
    t += kS;
    Report("r0", x, 2.0, t, "far", robot_status_t::NAV_FOLLOWING);
    Drain();
    server.Tick(t);
  }
  EXPECT_EQ(server.events().Get("tasks_no_progress"), 1);
  EXPECT_EQ(server.tasks().Find("far")->attempts, 2) << "re-queued and dispatched again";
}

TEST_F(FleetServerTest, BadSubmissionsAreRejectedCountedAndAnswered) {
  FleetServerNode server(lcm_, map_, nullptr, options_, 1000);
  const int64_t t = 10 * kS;
  server.Tick(t);
  auto unsigned_task = Task("u", 2, 2, t);
  unsigned_task.auth.key_id = 0;
  lcm_.publish(ch::kTaskSubmit, &unsigned_task);
  auto nan = Task("nan", std::nan(""), 2, t);
  lcm_.publish(ch::kTaskSubmit, &nan);
  auto outside = Task("far", 500, 500, t);
  lcm_.publish(ch::kTaskSubmit, &outside);
  auto good = Task("ok", 2, 2, t);
  lcm_.publish(ch::kTaskSubmit, &good);
  lcm_.publish(ch::kTaskSubmit, &good);  // replayed bytes
  const uint8_t junk[5] = {1, 2, 3, 4, 5};
  lcm_.publish(ch::kTaskSubmit, junk, sizeof(junk));
  lcm_.publish(ch::Status("r0"), junk, sizeof(junk));
  Drain();
  EXPECT_EQ(server.rejected().Get("bad_signature"), 1);
  EXPECT_EQ(server.rejected().Get("nan"), 1);
  EXPECT_EQ(server.rejected().Get("outside_map"), 1);
  EXPECT_EQ(server.rejected().Get("replayed"), 1);
  EXPECT_EQ(server.rejected().Get("malformed"), 2);
  EXPECT_EQ(server.tasks().tasks().size(), 1u);
  EXPECT_EQ(heard_.task["far"].state, task_status_t::TASK_REJECTED);
  EXPECT_EQ(heard_.task["far"].failure_reason, task_status_t::FAIL_OUTSIDE_MAP);
  EXPECT_EQ(heard_.task["ok"].state, task_status_t::TASK_QUEUED);
}

TEST_F(FleetServerTest, ARestartedServerKeepsItsTasks) {
  testing_support::ScratchDir dir("server");
  const std::string db = dir.Path("fleet.db");
  const int64_t t = 10 * kS;
  {
    auto store = io::TaskStore::Open(db);
    ASSERT_TRUE(store) << store.error();
    FleetServerNode server(lcm_, map_, store->get(), options_, 1000);
    server.Tick(t);
    auto a = Task("a", 2, 2, t);
    lcm_.publish(ch::kTaskSubmit, &a);
    Drain();
    ASSERT_EQ(server.tasks().tasks().size(), 1u);
  }
  auto store = io::TaskStore::Open(db);
  ASSERT_TRUE(store) << store.error();
  lcm::LCM other("memq://");
  FleetServerNode restarted(other, map_, store->get(), options_, 2000);
  ASSERT_NE(restarted.tasks().Find("a"), nullptr);
  EXPECT_EQ(restarted.tasks().Find("a")->state, fleet::TaskState::kQueued);
}

}  // namespace
}  // namespace sonarfleet::server
