#include "tools/load/fleet_load.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <sonarfleet/heartbeat_t.hpp>
#include <sonarfleet/robot_directive_t.hpp>
#include <sonarfleet/robot_status_t.hpp>
#include <sonarfleet/task_status_t.hpp>
#include <sonarfleet/task_t.hpp>

#include "core/bridge/decode.h"
#include "tools/load/proc_stats.h"
#include "tools/load/verdict.h"

namespace sonarfleet::tools {
namespace {

// Records what the load generator publishes, like a server would see it.
struct Listener {
  explicit Listener(lcm::LCM& lcm) {
    lcm.subscribe("STATUS_.*", &Listener::OnStatus, this)->setQueueCapacity(100000);
    lcm.subscribe("HEARTBEAT", &Listener::OnHeartbeat, this)->setQueueCapacity(100000);
    lcm.subscribe("TASK_SUBMIT", &Listener::OnTask, this)->setQueueCapacity(100000);
  }
  void OnStatus(const lcm::ReceiveBuffer* rbuf, const std::string& channel) {
    auto s = bridge::Decode<robot_status_t>(rbuf, channel);
    ASSERT_TRUE(s.ok());
    EXPECT_EQ(channel, "STATUS_" + s->robot_id);
    ++statuses[s->robot_id];
    last[s->robot_id] = *s;
  }
  void OnHeartbeat(const lcm::ReceiveBuffer*, const std::string&) { ++heartbeats; }
  void OnTask(const lcm::ReceiveBuffer* rbuf, const std::string& channel) {
    auto t = bridge::Decode<task_t>(rbuf, channel);
    ASSERT_TRUE(t.ok());
    EXPECT_NE(t->auth.key_id, 0);  // signed
    tasks.push_back(*t);
  }
  std::map<std::string, int> statuses;
  std::map<std::string, robot_status_t> last;
  int heartbeats = 0;
  std::vector<task_t> tasks;
};

security::FleetKey OperatorKey() {
  security::FleetKey k;
  k.id = 2;
  k.role = security::KeyRole::kOperator;
  k.secret.assign(32, 7);
  return k;
}

void Drain(lcm::LCM& lcm) {
  while (lcm.handleTimeout(0) > 0) {
  }
}

TEST(FleetLoadTest, PublishesEveryRobotAtItsRateAndFollowsDirectives) {
  lcm::LCM lcm("memq://");
  ASSERT_TRUE(lcm.good());
  Listener listen(lcm);
  FleetLoadOptions o;
  o.robots = 20;
  o.task_rate_hz = 2.0;
  o.task_drive_s = 1.0;
  int64_t now = 1'000'000'000;
  FleetLoad load(lcm, o, {geometry::Pose2(1, 2, 0)}, {Eigen::Vector2d(3, 4)}, OperatorKey(), [&] { return now; },
                 now);
  load.StartWindow(now);
  // 2 s in 1 ms steps: 20 statuses per robot (10 Hz), 2 heartbeats each, 3 tasks (2 Hz).
  for (int step = 0; step < 2000; ++step) {
    load.Tick(now);
    Drain(lcm);
    ++now;
    now += 999;
  }
  ASSERT_EQ(listen.statuses.size(), 20u);
  for (const auto& [id, n] : listen.statuses) EXPECT_NEAR(n, 20, 1) << id;
  EXPECT_NEAR(listen.heartbeats, 40, 20);
  ASSERT_EQ(listen.tasks.size(), 3u);  // at 0.5, 1 and 1.5 s
  EXPECT_DOUBLE_EQ(listen.tasks[0].target.x_m, 3.0);
  EXPECT_EQ(listen.last["load0"].localization_state, robot_status_t::LOC_LOCALIZED);
  EXPECT_EQ(listen.last["load0"].navigation_state, robot_status_t::NAV_IDLE);
  EXPECT_DOUBLE_EQ(listen.last["load0"].pose.y_m, 2.0);

  // A directive with a task: the robot follows, then reports arrival at the target.
  robot_directive_t d{};
  d.utime = now;
  d.robot_id = "load3";
  d.mode = robot_directive_t::MODE_RUN;
  d.has_task = true;
  d.task = listen.tasks[0];
  lcm.publish("DIRECTIVE_load3", &d);
  Drain(lcm);
  for (int step = 0; step < 500; ++step, now += 1000) load.Tick(now), Drain(lcm);
  EXPECT_EQ(listen.last["load3"].navigation_state, robot_status_t::NAV_FOLLOWING);
  EXPECT_EQ(listen.last["load3"].task_id, listen.tasks[0].task_id);
  for (int step = 0; step < 700; ++step, now += 1000) load.Tick(now), Drain(lcm);
  EXPECT_EQ(listen.last["load3"].navigation_state, robot_status_t::NAV_ARRIVED);
  EXPECT_DOUBLE_EQ(listen.last["load3"].pose.x_m, 3.0);
  // The server says it is done and sends an idle directive: the robot is idle again.
  task_status_t st{};
  st.utime = now;
  st.task_id = listen.tasks[0].task_id;
  st.state = task_status_t::TASK_SUCCEEDED;
  lcm.publish("TASK_STATUS", &st);
  d.has_task = false;
  d.mode = robot_directive_t::MODE_IDLE;
  d.task = task_t{};
  lcm.publish("DIRECTIVE_load3", &d);
  Drain(lcm);
  for (int step = 0; step < 200; ++step, now += 1000) load.Tick(now), Drain(lcm);
  EXPECT_EQ(listen.last["load3"].navigation_state, robot_status_t::NAV_IDLE);
  load.EndWindow(now);
  const FleetLoadReport r = load.Report();
  EXPECT_EQ(r.statuses_sent, r.statuses_sent_total);
  EXPECT_NEAR(r.statuses_sent, 20 * 10 * r.window_s, 20);
  EXPECT_EQ(r.directives, 2);
  EXPECT_EQ(r.robots_without_directive, 19);
  EXPECT_EQ(r.tasks_done, 1);
  EXPECT_EQ(r.done_latency.count, 1);
}

TEST(FleetLoadTest, DirectiveRateAndGapsInTheWindow) {
  lcm::LCM lcm("memq://");
  FleetLoadOptions o;
  o.robots = 2;
  o.task_rate_hz = 0;
  int64_t now = 0;
  FleetLoad load(lcm, o, {}, {}, std::nullopt, [&] { return now; }, now);
  load.StartWindow(now);
  // load0 gets a directive every 0.5 s, load1 only at 1 s and 4 s.
  for (int i = 1; i <= 10; ++i) {
    now = i * 500'000;
    robot_directive_t d{};
    d.utime = now - 2000;  // 2 ms old on arrival
    d.robot_id = "load0";
    d.mode = robot_directive_t::MODE_IDLE;
    lcm.publish("DIRECTIVE_load0", &d);
    if (i == 2 || i == 8) {
      d.robot_id = "load1";
      lcm.publish("DIRECTIVE_load1", &d);
    }
    Drain(lcm);
  }
  load.EndWindow(5'000'000);
  const FleetLoadReport r = load.Report();
  EXPECT_EQ(r.directives, 12);
  EXPECT_NEAR(r.directive_hz_min, 2 / 5.0, 1e-9);
  EXPECT_NEAR(r.directive_hz_mean, (10 + 2) / 5.0 / 2, 1e-9);
  EXPECT_NEAR(r.directive_gap_max_s, 3.0, 1e-9);  // load1 from 1 s to 4 s
  EXPECT_NEAR(r.directive_age.p99_s, 0.002, 1e-9);
  // And the verdict: load1's rate and gap fail; load0 alone would pass.
  ServerFigures s;
  s.cpu_pct = 10;
  Verdict v = Judge(r, s, VerdictOptions{});
  EXPECT_FALSE(v.handled);
  EXPECT_NE(std::find(v.reasons.begin(), v.reasons.end(), "directive_rate"), v.reasons.end());
  EXPECT_NE(std::find(v.reasons.begin(), v.reasons.end(), "directive_gap"), v.reasons.end());
}

TEST(VerdictTest, EachCriterionFailsAlone) {
  FleetLoadReport ok;
  ok.window_s = 10;
  ok.robots = 100;
  ok.status_expected = 10000;
  ok.statuses_sent = 10000;
  ok.directive_hz_min = 1.9;  // 19 of 20: one short is the window's phase
  ok.directive_hz_mean = 2;
  ok.directive_gap_max_s = 0.55;
  ok.tasks_sent = 10;
  ok.tasks_done = 9;
  ok.done_latency.count = 9;
  ok.done_latency.p99_s = 0.1;
  ServerFigures s;
  s.cpu_pct = 50;
  EXPECT_TRUE(Judge(ok, s, {}).handled);
  auto only = [&](FleetLoadReport l, ServerFigures f) {
    const Verdict v = Judge(l, f, {});
    EXPECT_FALSE(v.handled);
    return v.reasons.size() == 1 ? v.reasons[0] : std::string("several");
  };
  FleetLoadReport l = ok;
  l.directive_hz_min = 1.6;  // 16 of 20: 17 < 18
  EXPECT_EQ(only(l, s), "directive_rate");
  l = ok;
  l.directive_gap_max_s = 1.2;
  EXPECT_EQ(only(l, s), "directive_gap");
  l = ok;
  l.tasks_unfinished = 1;
  EXPECT_EQ(only(l, s), "tasks_unfinished");
  l = ok;
  l.done_latency.p99_s = 1.5;
  EXPECT_EQ(only(l, s), "task_done_latency");
  l = ok;
  l.statuses_sent = 9800;
  EXPECT_EQ(only(l, s), "loadgen_behind");
  ServerFigures f = s;
  f.cpu_pct = 95;
  EXPECT_EQ(only(ok, f), "server_cpu");
  f = s;
  f.drops = 1;
  EXPECT_EQ(only(ok, f), "server_drops");
  f = s;
  f.rx_queue_max_kb = 2000;
  EXPECT_EQ(only(ok, f), "server_backlog");
  f = s;
  f.loadgen_drops = 3;
  EXPECT_EQ(only(ok, f), "loadgen_drops");
  f = s;
  f.alive = false;
  EXPECT_EQ(only(ok, f), "server_exited");
  const std::string json = FormatJson(ok, s, Judge(ok, s, {}));
  EXPECT_NE(json.find("\"handled\": true"), std::string::npos);
  EXPECT_NE(json.find("\"statuses_sent\": 10000,"), std::string::npos);  // counts stay exact
}

TEST(ProcStatsTest, ParsesProcNetUdpRowsOfTheGivenSockets) {
  const std::string table =
      "   sl  local_address rem_address   st tx_queue rx_queue tr tm->when retrnsmt   uid  timeout inode ref pointer "
      "drops\n"
      " 1405: 00000000:1DF3 00000000:0000 07 00000000:00000A00 00:00000000 00000000     0        0 1175329 2 "
      "0000000001a8978f 17\n"
      "11647: 00000000:C5F5 00000000:0000 07 00000000:00000000 00:00000000 00000000     0        0 1175327 2 "
      "0000000065bff550 0\n"
      " 1406: 00000000:1DF3 00000000:0000 07 00000000:00000100 00:00000000 00000000     0        0 99 2 "
      "0000000001a8978f 5\n"
      "garbage\n";
  const UdpSocketStats s = ParseProcNetUdp(table, {1175329, 1175327});
  EXPECT_EQ(s.sockets, 2);
  EXPECT_EQ(s.rx_queue_bytes, 0xA00);
  EXPECT_EQ(s.drops, 17);
  EXPECT_EQ(ParseProcNetUdp(table, {}).sockets, 0);
}

TEST(ProcStatsTest, ReadsThisProcess) {
  const int self = static_cast<int>(getpid());
  auto cpu = ReadCpuSeconds(self);
  ASSERT_TRUE(cpu.ok()) << cpu.error();
  EXPECT_GE(*cpu, 0.0);
  auto rss = ReadMemoryMb(self);
  ASSERT_TRUE(rss.ok()) << rss.error();
  EXPECT_GT(*rss, 0.1);
  EXPECT_LT(*rss, 10000.0);
  auto wait = ReadRunDelaySeconds(self);
  ASSERT_TRUE(wait.ok()) << wait.error();
  EXPECT_GE(*wait, 0.0);
  EXPECT_FALSE(ReadCpuSeconds(-5).ok());
  EXPECT_FALSE(ReadRunDelaySeconds(-5).ok());
  EXPECT_FALSE(ReadMemoryMb(self, "NoSuchKey").ok());
}

}  // namespace
}  // namespace sonarfleet::tools
