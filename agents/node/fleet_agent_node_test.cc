#include "agents/node/fleet_agent_node.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <lcm/lcm-cpp.hpp>
#include <sonarfleet/drive_command_t.hpp>
#include <sonarfleet/robot_directive_t.hpp>
#include <sonarfleet/robot_status_t.hpp>
#include <sonarfleet/sim_clock_t.hpp>

#include "core/bridge/channels.h"
#include "core/io/map_io.h"
#include "core/io/robot_model_io.h"

namespace sonarfleet::agents {
namespace {

namespace ch = bridge::channels;
constexpr int64_t kS = 1'000'000;

struct Listener {
  std::vector<robot_status_t> status;
  std::vector<drive_command_t> drive;
  void OnStatus(const lcm::ReceiveBuffer*, const std::string&, const robot_status_t* s) { status.push_back(*s); }
  void OnDrive(const lcm::ReceiveBuffer*, const std::string&, const drive_command_t* d) { drive.push_back(*d); }
};

class FleetAgentNodeTest : public ::testing::Test {
 protected:
  void SetUp() override {
    auto model = io::LoadRobotModel(std::string(SONARFLEET_SOURCE_DIR) + "/config/robots/default.yaml");
    ASSERT_TRUE(model.ok()) << model.error();
    model_ = *model;
    auto map = io::LoadRosMap(std::string(SONARFLEET_SOURCE_DIR) + "/maps/classroom.yaml");
    ASSERT_TRUE(map.ok()) << map.error();
    map_ = map->grid;
    table_ = std::make_shared<localization::SonarRangeTable>(map_, model_.sonar.model);
    options_.robot_id = "r0";
    options_.localizer.mcl.initial_particles = 2000;
    ASSERT_TRUE(options_.fleet_keys.Add({1, security::KeyRole::kServer, security::RandomSecret()}));
    ASSERT_TRUE(options_.fleet_keys.Add({2, security::KeyRole::kOperator, security::RandomSecret()}));
  }
  // Signed by the fleet server's key, as the server will.
  robot_directive_t Signed(robot_directive_t d) {
    bridge::Sign(&d, *options_.fleet_keys.Find(1), ++seq_, d.utime);
    return d;
  }
  // Signed at utime, published on memq_, and handled.
  void Send(robot_directive_t d, int64_t utime) {
    d.utime = utime;
    d = Signed(d);
    memq_.publish(ch::Directive("r0"), &d);
    Drain();
  }
  void Drain() {
    while (memq_.handleTimeout(0) > 0) {
    }
  }
  lcm::LCM memq_{"memq://"};
  int64_t seq_ = 100;
  robot::RobotModel model_;
  grid::OccupancyGrid map_;
  std::shared_ptr<localization::SonarRangeTable> table_;
  FleetAgentOptions options_;
};

robot_directive_t Directive(const std::string& robot, int8_t mode, double x, double y, const std::string& task) {
  robot_directive_t d{};
  d.utime = 1;
  d.robot_id = robot;
  d.mode = mode;
  d.has_task = !task.empty();
  d.task.task_id = task;
  d.task.target.x_m = x;
  d.task.target.y_m = y;
  d.task.tolerance_xy_m = 0.2;
  d.task.tolerance_theta_rad = -1;
  d.num_waypoints = 0;
  return d;
}

TEST_F(FleetAgentNodeTest, BadInputIsCountedAndReportedNeverFatal) {
  lcm::LCM lcm("memq://");
  ASSERT_TRUE(lcm.good());
  FleetAgentNode node(lcm, model_, map_, table_, options_);
  Listener listener;
  lcm.subscribe(ch::Status("r0"), &Listener::OnStatus, &listener);
  lcm.subscribe(ch::Drive("r0"), &Listener::OnDrive, &listener);

  const uint8_t garbage[7] = {9, 9, 9, 9, 9, 9, 9};
  lcm.publish(ch::Directive("r0"), garbage, sizeof(garbage));  // malformed
  lcm.publish(ch::Odometry("r0"), garbage, sizeof(garbage));   // malformed
  lcm.publish(ch::Sonar("r0"), garbage, sizeof(garbage));      // malformed
  node.Tick(900'000);  // the agent's clock, against which directives must be fresh
  auto other = Signed(Directive("r9", robot_directive_t::MODE_RUN, 1, 1, "t0"));
  lcm.publish(ch::Directive("r0"), &other);  // robot id mismatch
  auto nan = Signed(Directive("r0", robot_directive_t::MODE_RUN, std::nan(""), 1, "t1"));
  lcm.publish(ch::Directive("r0"), &nan);  // NaN goal
  auto outside = Signed(Directive("r0", robot_directive_t::MODE_RUN, 500.0, 500.0, "t2"));
  lcm.publish(ch::Directive("r0"), &outside);  // goal outside the map
  auto bad_mode = Signed(Directive("r0", 42, 1, 1, "t3"));
  lcm.publish(ch::Directive("r0"), &bad_mode);
  auto nan_cap = Directive("r0", robot_directive_t::MODE_RUN, 1, 1, "t4");
  nan_cap.max_v_mps = std::nan("");
  nan_cap = Signed(nan_cap);
  lcm.publish(ch::Directive("r0"), &nan_cap);
  while (lcm.handleTimeout(0) > 0) {
  }
  node.Tick(1'000'000);
  while (lcm.handleTimeout(0) > 0) {
  }
  EXPECT_EQ(node.rejected().Get("malformed"), 3);
  EXPECT_EQ(node.rejected().Get("robot_id_mismatch"), 1);
  EXPECT_EQ(node.rejected().Get("invalid_goal"), 2);
  EXPECT_EQ(node.rejected().Get("bad_mode"), 1);
  EXPECT_EQ(node.rejected().Get("nan"), 1) << "a NaN speed cap";
  ASSERT_FALSE(listener.status.empty());
  const robot_status_t& s = listener.status.back();
  EXPECT_EQ(s.error_code, robot_status_t::ERROR_GOAL_OUTSIDE_MAP) << s.error_detail;
  EXPECT_NE(s.error_detail.find("t2"), std::string::npos);
  bool counted = false;
  for (const auto& c : s.counters) counted |= c.name == "malformed" && c.value == 3;
  EXPECT_TRUE(counted) << "rejections are visible in the status message";
  ASSERT_FALSE(listener.drive.empty());
  EXPECT_TRUE(std::isfinite(listener.drive.back().v_mps));
}

// The other robots' status tells where they are: an echo off a localized one is no
// evidence against our own place. Stale, unlocalized and broken reports tell nothing.
TEST_F(FleetAgentNodeTest, HearsWhereTheOtherLocalizedRobotsAre) {
  lcm::LCM lcm("memq://");
  ASSERT_TRUE(lcm.good());
  FleetAgentNode node(lcm, model_, map_, table_, options_);
  const auto status = [&](const std::string& id, double x, int8_t loc) {
    robot_status_t s{};
    s.robot_id = id;
    s.pose.x_m = x;
    s.pose.y_m = 2.0;
    s.localization_state = loc;
    lcm.publish(ch::Status(id), &s);
  };
  const auto known = [&] { return node.localizer().mcl().known_robots(); };
  node.Tick(1 * kS);
  status("r1", 3.0, robot_status_t::LOC_LOCALIZED);
  status("r2", 4.0, robot_status_t::LOC_CONVERGING);
  status("r3", std::nan(""), robot_status_t::LOC_LOCALIZED);
  const uint8_t garbage[5] = {1, 2, 3, 4, 5};
  lcm.publish(ch::Status("r4"), garbage, sizeof(garbage));
  while (lcm.handleTimeout(0) > 0) {
  }
  node.Tick(1 * kS + 100'000);  // also publishes our own STATUS_r0, which is not a peer
  while (lcm.handleTimeout(0) > 0) {
  }
  node.Tick(1 * kS + 200'000);
  ASSERT_EQ(known().size(), 1u);
  EXPECT_DOUBLE_EQ(known()[0].position.x(), 3.0);
  EXPECT_DOUBLE_EQ(known()[0].radius_m, model_.radius_m);
  EXPECT_EQ(node.rejected().Get("peer_status_malformed"), 1);
  EXPECT_EQ(node.rejected().Get("peer_status_nan"), 1);
  status("r1", 3.0, robot_status_t::LOC_LOST);
  while (lcm.handleTimeout(0) > 0) {
  }
  node.Tick(1 * kS + 300'000);
  EXPECT_TRUE(known().empty()) << "a robot that says it is lost is nowhere known";
  status("r2", 4.0, robot_status_t::LOC_LOCALIZED);
  while (lcm.handleTimeout(0) > 0) {
  }
  node.Tick(1 * kS + 400'000);
  EXPECT_EQ(known().size(), 1u);
  node.Tick(3 * kS);
  EXPECT_TRUE(known().empty()) << "not heard for over a second";
}

// robot_directive_t::max_v_mps caps the forward speed (traffic); NaN is rejected.
TEST_F(FleetAgentNodeTest, KeepsToTheDirectivesSpeedCap) {
  const auto fastest = [&](double cap) {
    lcm::LCM lcm("memq://");
    FleetAgentNode node(lcm, model_, map_, table_, options_);
    Listener listener;
    lcm.subscribe(ch::Drive("r0"), &Listener::OnDrive, &listener);
    node.Tick(1 * kS);
    auto d = Directive("r0", robot_directive_t::MODE_RUN, 5.0, 3.0, "t1");
    d.max_v_mps = cap;
    d.utime = 1 * kS;
    d = Signed(d);
    lcm.publish(ch::Directive("r0"), &d);
    double v = 0.0;
    for (int64_t t = 1 * kS + 50'000; t <= 6 * kS; t += 50'000) {
      while (lcm.handleTimeout(0) > 0) {
      }
      node.Tick(t);
    }
    while (lcm.handleTimeout(0) > 0) {
    }
    EXPECT_DOUBLE_EQ(node.speed_cap_mps(), std::max(0.0, cap));
    for (const auto& m : listener.drive)
      if (m.utime > 1 * kS) v = std::max(v, std::abs(m.v_mps));  // after the directive
    return v;
  };
  // Not localized, it explores to localize; with no sonar data yet it creeps (0.05 m/s).
  EXPECT_GT(fastest(0.0), 0.04) << "at its own speed";
  EXPECT_LE(fastest(0.02), 0.02 + 1e-9);
  EXPECT_GT(fastest(-1.0), 0.04) << "<= 0: no cap";
}

// Anyone on the classroom network can publish on DIRECTIVE_r0: only fresh directives
// signed with the server's key move the robot.
TEST_F(FleetAgentNodeTest, ObeysOnlyFreshDirectivesSignedByTheServer) {
  lcm::LCM lcm("memq://");
  FleetAgentNode node(lcm, model_, map_, table_, options_);
  node.Tick(900'000);
  const navigation::NavState before = node.nav_state();
  auto drain = [&] {
    while (lcm.handleTimeout(0) > 0) {
    }
  };
  auto unsigned_goal = Directive("r0", robot_directive_t::MODE_RUN, 2, 2, "u1");
  lcm.publish(ch::Directive("r0"), &unsigned_goal);
  auto forged = Signed(Directive("r0", robot_directive_t::MODE_RUN, 2, 2, "u2"));
  forged.task.target.x_m = 3.0;  // changed after signing
  lcm.publish(ch::Directive("r0"), &forged);
  auto by_operator = Directive("r0", robot_directive_t::MODE_RUN, 2, 2, "u3");
  bridge::Sign(&by_operator, *options_.fleet_keys.Find(2), 1, by_operator.utime);
  lcm.publish(ch::Directive("r0"), &by_operator);
  auto old = Directive("r0", robot_directive_t::MODE_RUN, 2, 2, "u4");
  old.utime = 900'000 - 60'000'000;  // signed a minute before the agent's clock
  old = Signed(old);
  lcm.publish(ch::Directive("r0"), &old);
  drain();
  EXPECT_EQ(node.rejected().Get("bad_signature"), 2);
  EXPECT_EQ(node.rejected().Get("wrong_key_role"), 1);
  EXPECT_EQ(node.rejected().Get("stale"), 1);
  node.Tick(950'000);
  EXPECT_EQ(node.nav_state(), before) << "no rejected directive set a goal";

  auto good = Signed(Directive("r0", robot_directive_t::MODE_STOP, 0, 0, ""));
  lcm.publish(ch::Directive("r0"), &good);
  lcm.publish(ch::Directive("r0"), &good);  // the same bytes again: a replay
  drain();
  EXPECT_EQ(node.rejected().Get("replayed"), 1);
  EXPECT_EQ(node.rejected().Get("bad_signature"), 2);
}

TEST_F(FleetAgentNodeTest, SaysNoMapWhileTheDirectiveNamesAVersionItDoesNotRun) {
  lcm::LCM lcm("memq://");
  options_.maps_from_server = true;
  options_.map_version = 1;
  FleetAgentNode node(lcm, model_, map_, table_, options_);
  Listener listener;
  lcm.subscribe(ch::Status("r0"), &Listener::OnStatus, &listener);
  auto drain = [&] {
    while (lcm.handleTimeout(0) > 0) {
    }
  };
  auto status_at = [&](int64_t utime) {
    listener.status.clear();
    node.Tick(utime);
    drain();
    return listener.status.empty() ? robot_status_t{} : listener.status.back();
  };
  EXPECT_EQ(status_at(1'000'000).error_code, robot_status_t::ERROR_NONE) << "no directive names a version yet";
  auto d = Directive("r0", robot_directive_t::MODE_RUN, 2, 2, "");
  d.map_version = 2;
  d.utime = 1'050'000;
  d = Signed(d);
  lcm.publish(ch::Directive("r0"), &d);
  drain();
  const robot_status_t waiting = status_at(1'200'000);
  EXPECT_EQ(waiting.error_code, robot_status_t::ERROR_NO_MAP);
  EXPECT_NE(waiting.error_detail.find("map version 2, running on 1"), std::string::npos) << waiting.error_detail;
  EXPECT_EQ(waiting.map_version, 1);
  node.SetMap(map_, table_, 2);  // fetched
  const robot_status_t taken = status_at(1'400'000);
  EXPECT_EQ(taken.error_code, robot_status_t::ERROR_NONE) << taken.error_detail;
  EXPECT_EQ(taken.map_version, 2);
}

TEST_F(FleetAgentNodeTest, AnswersEverySimClockTickOnceWithItsTime) {
  lcm::LCM lcm("memq://");
  FleetAgentNode node(lcm, model_, map_, table_, options_);
  Listener listener;
  lcm.subscribe(ch::Drive("r0"), &Listener::OnDrive, &listener);
  for (int64_t t : {1'000'000, 1'050'000, 1'050'000, 1'100'000}) {  // the middle one is a resend
    sim_clock_t c{};
    c.utime = t;
    c.lockstep = true;
    lcm.publish(ch::kSimClock, &c);
    while (lcm.handleTimeout(0) > 0) {
    }
  }
  ASSERT_EQ(listener.drive.size(), 4u);
  EXPECT_EQ(listener.drive[0].utime, 1'000'000);
  EXPECT_EQ(listener.drive[1].utime, 1'050'000);
  EXPECT_EQ(listener.drive[2].utime, 1'050'000);
  EXPECT_EQ(listener.drive[2].v_mps, listener.drive[1].v_mps) << "a resent tick gets the same answer";
  EXPECT_EQ(listener.drive[3].utime, 1'100'000);
  EXPECT_TRUE(node.follows_sim_clock());
}

// An agent started before the simulator ticks on the wall clock, then follows SIM_CLOCK (far
// smaller): it must go on publishing its STATUS on the new clock.
TEST_F(FleetAgentNodeTest, KeepsReportingStatusWhenTheSimulatorClockTakesOver) {
  lcm::LCM lcm("memq://");
  FleetAgentNode node(lcm, model_, map_, table_, options_);
  Listener listener;
  lcm.subscribe(ch::Status("r0"), &Listener::OnStatus, &listener);
  node.Tick(1'700'000'000'000'000);  // the wall clock
  while (lcm.handleTimeout(0) > 0) {
  }
  ASSERT_FALSE(listener.status.empty());
  listener.status.clear();
  for (int64_t t = 1'000'000; t <= 1'500'000; t += 50'000) {
    sim_clock_t c{};
    c.utime = t;
    c.lockstep = true;
    lcm.publish(ch::kSimClock, &c);
    while (lcm.handleTimeout(0) > 0) {
    }
  }
  ASSERT_FALSE(listener.status.empty()) << "no STATUS after the clock switched to sim time";
  EXPECT_EQ(listener.status.front().utime, 1'000'000);
  // 10 Hz over 0.5 s of sim time.
  EXPECT_NEAR(static_cast<double>(listener.status.size()), 0.5 / options_.status_period_s + 1, 1.0);
}

void AddWaypoint(robot_directive_t* d, double x, double y, int64_t reservation_utime) {
  pose2d_t w{};
  w.x_m = x;
  w.y_m = y;
  d->waypoints.push_back(w);
  d->reservation_utime.push_back(reservation_utime);
  d->num_waypoints = static_cast<int32_t>(d->waypoints.size());
}

// Traffic: the robot may enter waypoints[i] only from reservation_utime[i] on, so the
// navigator gets the route up to the waypoint before the first one still reserved for later.
TEST_F(FleetAgentNodeTest, FollowsTheReservedRouteEnteringNoWaypointBeforeItsTime) {
  FleetAgentNode node(memq_, model_, map_, table_, options_);
  node.Tick(1 * kS);
  robot_directive_t d = Directive("r0", robot_directive_t::MODE_RUN, 4.5, 5.0, "t1");
  AddWaypoint(&d, 2.5, 5.0, 0);
  AddWaypoint(&d, 3.0, 5.0, 3 * kS);
  AddWaypoint(&d, 3.5, 5.0, INT64_MAX);  // another robot has not left it yet
  Send(d, 1 * kS);
  node.Tick(1 * kS + 50'000);
  const navigation::Navigator& nav = node.navigator();
  ASSERT_TRUE(nav.has_route());
  ASSERT_EQ(nav.route().size(), 1u);
  EXPECT_TRUE(nav.hold_at_end()) << "waits at (2.5, 5) until 3 s";
  node.Tick(3 * kS);
  ASSERT_EQ(nav.route().size(), 2u);
  EXPECT_DOUBLE_EQ(nav.route().back().x(), 3.0);
  EXPECT_TRUE(nav.hold_at_end());
  // The server drops the waypoint entered and frees the last one: the whole route.
  robot_directive_t next = Directive("r0", robot_directive_t::MODE_RUN, 4.5, 5.0, "t1");
  AddWaypoint(&next, 3.0, 5.0, 3 * kS);
  AddWaypoint(&next, 3.5, 5.0, 4 * kS);
  Send(next, 3 * kS + 100'000);
  node.Tick(4 * kS);
  ASSERT_EQ(nav.route().size(), 2u);
  EXPECT_FALSE(nav.hold_at_end()) << "on to the task's target";
  ASSERT_TRUE(nav.goal().has_value());
  EXPECT_EQ(nav.goal()->id, "t1");
  // No waypoints: plan freely, as without traffic.
  Send(Directive("r0", robot_directive_t::MODE_RUN, 4.5, 5.0, "t1"), 4 * kS + 100'000);
  node.Tick(4 * kS + 150'000);
  EXPECT_FALSE(nav.has_route());
  EXPECT_EQ(node.rejected().Get("bad_waypoints"), 0);
}

// A re-plan can withdraw a permission: the robot was allowed through three waypoints, the
// new plan makes it wait at its node first. The agent must stop and hold there, not take
// the new (shorter) allowed part for "waypoints entered" and drive on: that put two
// robots into one node in the corridor test (docs/traffic.md).
TEST_F(FleetAgentNodeTest, AWithdrawnPermissionStopsTheRobotAtOnce) {
  FleetAgentNode node(memq_, model_, map_, table_, options_);
  node.Tick(1 * kS);
  const navigation::Navigator& nav = node.navigator();
  // Task t1 with a route along y = 5: (x, reservation time) per waypoint; sent at `at`.
  auto send = [&](std::vector<std::pair<double, int64_t>> route, int64_t at) {
    robot_directive_t d = Directive("r0", robot_directive_t::MODE_RUN, 4.5, 5.0, "t1");
    for (const auto& [x, reservation] : route) AddWaypoint(&d, x, 5.0, reservation);
    Send(d, at);
    node.Tick(at + 50'000);
  };
  send({{2.5, 0}, {3.0, 0}, {3.5, 0}, {4.0, INT64_MAX}}, 1 * kS);
  ASSERT_EQ(nav.route().size(), 3u);
  // A new plan with nothing allowed (what the server sent before it named the node to
  // wait at): stop where it is. This one was taken for "all three entered".
  send({{2.5, INT64_MAX}, {3.0, INT64_MAX}}, 1 * kS + 20'000);
  EXPECT_TRUE(nav.route().empty());
  EXPECT_TRUE(nav.hold_at_end());
  // The new plan: wait at (2.0, 5.0), its node, before anything else.
  send({{2.0, 0}, {2.5, INT64_MAX}, {3.0, INT64_MAX}}, 1 * kS + 100'000);
  ASSERT_EQ(nav.route().size(), 1u);
  EXPECT_DOUBLE_EQ(nav.route().front().x(), 2.0);
  EXPECT_TRUE(nav.hold_at_end());
  // Waypoints entered drop off the front of the same route: nothing changes.
  send({{2.5, 0}, {3.0, 0}, {3.5, INT64_MAX}}, 1 * kS + 300'000);
  ASSERT_EQ(nav.route().size(), 2u);
  send({{3.0, 0}, {3.5, INT64_MAX}}, 1 * kS + 400'000);
  EXPECT_EQ(nav.route().size(), 2u) << "the navigator keeps its route through (2.5, 5)";
}

TEST_F(FleetAgentNodeTest, AnIdleRobotWithARouteMovesAsideAndMalformedRoutesAreRejected) {
  FleetAgentNode node(memq_, model_, map_, table_, options_);
  node.Tick(1 * kS);
  robot_directive_t aside = Directive("r0", robot_directive_t::MODE_IDLE, 0, 0, "");
  AddWaypoint(&aside, 2.5, 5.0, 0);
  AddWaypoint(&aside, 2.5, 5.5, 0);
  Send(aside, 1 * kS);
  node.Tick(1 * kS + 50'000);
  const navigation::Navigator& nav = node.navigator();
  ASSERT_TRUE(nav.goal().has_value()) << "a goal at the route's end";
  EXPECT_DOUBLE_EQ(nav.goal()->pose.y, 5.5);
  EXPECT_TRUE(nav.has_route());
  EXPECT_FALSE(nav.hold_at_end());
  // Idle without a route: stand still, as before.
  Send(Directive("r0", robot_directive_t::MODE_IDLE, 0, 0, ""), 1 * kS + 100'000);
  EXPECT_FALSE(nav.goal().has_value());

  robot_directive_t too_many = Directive("r0", robot_directive_t::MODE_RUN, 4.5, 5.0, "t2");
  for (int i = 0; i <= robot_directive_t::MAX_NUM_WAYPOINTS; ++i) AddWaypoint(&too_many, 2.5, 5.0, 0);
  Send(too_many, 1 * kS + 200'000);
  robot_directive_t nan = Directive("r0", robot_directive_t::MODE_RUN, 4.5, 5.0, "t3");
  AddWaypoint(&nan, std::nan(""), 5.0, 0);
  Send(nan, 1 * kS + 300'000);
  EXPECT_EQ(node.rejected().Get("bad_waypoints"), 2);
  EXPECT_FALSE(nav.goal().has_value()) << "neither set a goal";
}

// Safe stop: with a server in charge, no valid directive for directive_timeout_s holds the
// robot and says ERROR_SERVER_TIMEOUT; the next valid directive takes over again. Without
// any directive ever (patrol, no server) nothing changes.
TEST_F(FleetAgentNodeTest, HoldsPositionWhenDirectivesStopAndResumesWhenTheyReturn) {
  lcm::LCM lcm("memq://");
  FleetAgentNode node(lcm, model_, map_, table_, options_);
  Listener listener;
  lcm.subscribe(ch::Status("r0"), &Listener::OnStatus, &listener);
  auto drain = [&] {
    while (lcm.handleTimeout(0) > 0) {
    }
  };
  auto last_status = [&](int64_t utime) {
    for (int64_t t = utime - 200'000; t <= utime; t += 50'000) node.Tick(t);
    drain();
    return listener.status.back();
  };
  EXPECT_EQ(last_status(5 * kS).error_code, robot_status_t::ERROR_NONE) << "no server yet: no timeout";
  auto run = Directive("r0", robot_directive_t::MODE_RUN, 5.0, 3.0, "t1");
  run.utime = 5 * kS;
  run = Signed(run);
  lcm.publish(ch::Directive("r0"), &run);
  drain();
  EXPECT_EQ(last_status(7 * kS).error_code, robot_status_t::ERROR_NONE);
  const robot_status_t held = last_status(9 * kS);  // 4 s without a directive
  EXPECT_EQ(held.error_code, robot_status_t::ERROR_SERVER_TIMEOUT) << held.error_detail;
  EXPECT_EQ(held.navigation_state, robot_status_t::NAV_PAUSED);
  EXPECT_EQ(held.task_id, "t1") << "the task is kept";
  auto again = Directive("r0", robot_directive_t::MODE_RUN, 5.0, 3.0, "t1");
  again.utime = 9 * kS;
  again = Signed(again);
  lcm.publish(ch::Directive("r0"), &again);
  drain();
  const robot_status_t resumed = last_status(10 * kS);
  EXPECT_EQ(resumed.error_code, robot_status_t::ERROR_NONE) << resumed.error_detail;
  EXPECT_NE(resumed.navigation_state, robot_status_t::NAV_PAUSED);
}

// A task the robot failed is repeated by every directive until the server has taken the
// failure in: those repeats are ignored, and the status keeps reporting the failure. An idle
// directive (no task for the robot) clears it, so when the server assigns the same task
// again (a retry) the robot takes it up as new work.
TEST_F(FleetAgentNodeTest, RetriesAFailedTaskAssignedAgainAfterAnIdleDirective) {
  FleetAgentNode node(memq_, model_, map_, table_, options_);
  Listener listener;
  memq_.subscribe(ch::Status("r0"), &Listener::OnStatus, &listener);
  int64_t now = 5 * kS;
  auto send = [&](int8_t mode, const std::string& task) {
    Send(Directive("r0", mode, 100.0, 100.0, task), now);  // far outside the map: the goal fails
    for (int k = 0; k < 4; ++k) node.Tick(now += 50'000);
    Drain();
    return listener.status.back();
  };
  node.Tick(now);
  robot_status_t s = send(robot_directive_t::MODE_RUN, "t1");
  EXPECT_EQ(node.rejected().Get("invalid_goal"), 1);
  EXPECT_EQ(s.task_id, "t1");
  EXPECT_EQ(s.navigation_state, robot_status_t::NAV_STUCK);
  EXPECT_NE(s.error_code, robot_status_t::ERROR_NONE);
  s = send(robot_directive_t::MODE_RUN, "t1");  // the same assignment, repeated
  EXPECT_EQ(node.rejected().Get("invalid_goal"), 1) << "a repeat is not retried";
  EXPECT_EQ(s.navigation_state, robot_status_t::NAV_STUCK);
  s = send(robot_directive_t::MODE_IDLE, "");
  EXPECT_EQ(s.task_id, "");
  EXPECT_EQ(s.error_code, robot_status_t::ERROR_NONE) << s.error_detail;
  EXPECT_NE(s.navigation_state, robot_status_t::NAV_STUCK);
  send(robot_directive_t::MODE_RUN, "t1");  // assigned again after the idle one: a retry
  EXPECT_EQ(node.rejected().Get("invalid_goal"), 2);
}

}  // namespace
}  // namespace sonarfleet::agents
