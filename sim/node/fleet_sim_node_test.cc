#include "sim/node/fleet_sim_node.h"

#include <gtest/gtest.h>

#include <cmath>
#include <lcm/lcm-cpp.hpp>
#include <sonarfleet/drive_command_t.hpp>
#include <sonarfleet/ground_truth_t.hpp>
#include <sonarfleet/sim_event_t.hpp>

#include "core/bridge/channels.h"

namespace sonarfleet::sim {
namespace {

namespace ch = bridge::channels;

World TwoRobotClassroom() {
  auto world = LoadWorld(ResolveWorldPath("classroom"), {DefaultRobotsDir()});
  EXPECT_TRUE(world.ok()) << world.error();
  world->robots.resize(2);
  return std::move(*world);
}

struct Recorder {
  std::vector<sim_event_t> events;
  std::map<std::string, ground_truth_t> last_truth;
  void OnEvent(const lcm::ReceiveBuffer*, const std::string&, const sim_event_t* e) { events.push_back(*e); }
  void OnTruth(const lcm::ReceiveBuffer*, const std::string&, const ground_truth_t* t) { last_truth[t->robot_id] = *t; }
};

drive_command_t Drive(const std::string& id, double v, double w) {
  drive_command_t d;
  d.utime = 0;
  d.robot_id = id;
  d.v_mps = v;
  d.omega_radps = w;
  return d;
}

TEST(FleetSimNode, BadCommandsAreCountedReportedAndIgnored) {
  lcm::LCM lcm("memq://");
  ASSERT_TRUE(lcm.good());
  FleetSimulatorOptions so;
  so.watchdog_timeout_s = 10.0;
  FleetSimulator sim(TwoRobotClassroom(), so);
  FleetSimNodeOptions no;
  no.speed = 0;  // as fast as possible
  no.duration_s = 1.0;
  no.quiet = true;
  FleetSimNode node(lcm, sim, no);
  Recorder rec;
  lcm.subscribe(ch::kSimEvent, &Recorder::OnEvent, &rec);
  lcm.subscribe(ch::RobotRegex(ch::kind::kGroundTruth), &Recorder::OnTruth, &rec);

  const std::string r0 = sim.world().robots[0].id, r1 = sim.world().robots[1].id;
  const uint8_t garbage[5] = {1, 2, 3, 4, 5};
  lcm.publish(ch::Drive(r0), garbage, sizeof(garbage));                     // malformed
  auto nan = Drive(r1, std::nan(""), 0.0);
  lcm.publish(ch::Drive(r1), &nan);                                         // NaN
  auto wrong = Drive("someone-else", 0.3, 0.0);
  lcm.publish(ch::Drive(r1), &wrong);                                       // id mismatch
  auto ghost = Drive("ghost", 0.3, 0.0);
  lcm.publish(ch::Drive("ghost"), &ghost);                                  // no such robot
  auto good = Drive(r0, 0.3, 0.0);
  lcm.publish(ch::Drive(r0), &good);

  std::atomic<bool> stop{false};
  EXPECT_EQ(node.Run(stop), 0);
  while (lcm.handleTimeout(0) > 0) {
  }
  EXPECT_EQ(node.rejected().Get("malformed"), 1);
  EXPECT_EQ(node.rejected().Get("nan"), 1);
  EXPECT_EQ(node.rejected().Get("robot_id_mismatch"), 1);
  EXPECT_EQ(node.rejected().Get("unknown_robot"), 1);
  int bad_events = 0;
  for (const auto& e : rec.events) bad_events += e.type == sim_event_t::EVENT_BAD_COMMAND;
  EXPECT_EQ(bad_events, 3) << "malformed, NaN and mismatched commands each reported on SIM_EVENT";

  // The good command moved r0 (about 0.3 m/s for 1 s less the acceleration ramp); the
  // rejected ones left r1 where it started.
  ASSERT_TRUE(rec.last_truth.count(r0) && rec.last_truth.count(r1));
  const auto& start0 = sim.world().robots[0].start;
  const auto& start1 = sim.world().robots[1].start;
  EXPECT_NEAR(std::hypot(rec.last_truth[r0].pose.x_m - start0.x, rec.last_truth[r0].pose.y_m - start0.y), 0.255, 0.03);
  EXPECT_NEAR(rec.last_truth[r1].pose.x_m, start1.x, 1e-9);
  EXPECT_NEAR(rec.last_truth[r1].pose.y_m, start1.y, 1e-9);
}

}  // namespace
}  // namespace sonarfleet::sim
