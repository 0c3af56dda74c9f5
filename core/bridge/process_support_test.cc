#include "core/bridge/process_support.h"

#include <gtest/gtest.h>

#include <cstdlib>
#include <lcm/lcm-cpp.hpp>
#include <sonarfleet/heartbeat_t.hpp>
#include <string>
#include <vector>

namespace sonarfleet::bridge {
namespace {

struct Counter {
  int n = 0;
  void On(const lcm::ReceiveBuffer*, const std::string&) { ++n; }
};

// Publishes `count` messages on each channel through memq and returns how many each
// subscriber received; the drop is configured before subscribing.
std::vector<int> Deliver(const MessageDropOptions& options, const std::vector<std::string>& channels, int count) {
  ConfigureMessageDrop(options);
  lcm::LCM lcm("memq://");
  std::vector<Counter> counters(channels.size());
  for (size_t i = 0; i < channels.size(); ++i) lcm.subscribe(channels[i], &Counter::On, &counters[i]);
  heartbeat_t hb{};
  for (int k = 0; k < count; ++k) {
    for (const auto& c : channels) lcm.publish(c, &hb);
    while (lcm.handleTimeout(0) > 0) {
    }
  }
  std::vector<int> n;
  for (const auto& c : counters) n.push_back(c.n);
  ConfigureMessageDrop(MessageDropOptions{});
  return n;
}

TEST(MessageDrop, PassesEverythingWhenOff) {
  const auto n = Deliver(MessageDropOptions{}, {"STATUS_r0", "TASK_STATUS"}, 500);
  EXPECT_EQ(n, (std::vector<int>{500, 500}));
}

TEST(MessageDrop, DropsTheConfiguredShareExceptOnBodyChannels) {
  MessageDropOptions o;
  o.percent = 20;
  o.seed = 7;
  const int count = 2000;
  const auto n = Deliver(o, {"STATUS_r0", "DIRECTIVE_r1", "SIM_CLOCK", "SONAR_r0", "DRIVE_r1"}, count);
  // Binomial(2000, 0.2): mean 400 dropped, sd sqrt(2000 * 0.2 * 0.8) = 17.9; 5 sd either side.
  for (int i = 0; i < 2; ++i) EXPECT_NEAR(n[i], count * 0.8, 5 * 17.9) << i;
  for (int i = 2; i < 5; ++i) EXPECT_EQ(n[i], count) << "exempt channel " << i;
}

TEST(MessageDrop, CountsAndIsSeeded) {
  MessageDropOptions o;
  o.percent = 20;
  o.seed = 3;
  ConfigureMessageDrop(o);
  lcm::LCM lcm("memq://");
  Counter a, clock;
  lcm.subscribe("TASK_SUBMIT", &Counter::On, &a);
  lcm.subscribe("SIM_CLOCK", &Counter::On, &clock);
  heartbeat_t hb{};
  for (int k = 0; k < 1000; ++k) {
    lcm.publish("TASK_SUBMIT", &hb);
    lcm.publish("SIM_CLOCK", &hb);
    while (lcm.handleTimeout(0) > 0) {
    }
  }
  const MessageDropCounts c = GetMessageDropCounts();
  EXPECT_EQ(c.received, 1000);
  EXPECT_EQ(c.exempt, 1000);
  EXPECT_EQ(c.dropped, 1000 - a.n);
  EXPECT_EQ(clock.n, 1000);
  ConfigureMessageDrop(MessageDropOptions{});
  // The same seed drops the same messages.
  const auto again = Deliver(o, {"TASK_SUBMIT"}, 1000);
  EXPECT_EQ(again[0], a.n);
  o.seed = 4;
  EXPECT_NE(Deliver(o, {"TASK_SUBMIT"}, 1000)[0], a.n);
}

TEST(MessageDrop, ReadsAndChecksTheEnvironment) {
  setenv("SONARFLEET_DROP_PERCENT", "20", 1);
  setenv("SONARFLEET_DROP_SEED", "42", 1);
  auto o = MessageDropOptionsFromEnvironment();
  ASSERT_TRUE(o) << o.error();
  EXPECT_DOUBLE_EQ(o->percent, 20.0);
  EXPECT_EQ(o->seed, 42u);
  for (const char* bad : {"abc", "120", "-1", "nan", "20%"}) {
    setenv("SONARFLEET_DROP_PERCENT", bad, 1);
    auto r = MessageDropOptionsFromEnvironment();
    EXPECT_FALSE(r) << bad;
    if (!r) {
      EXPECT_NE(r.error().find("SONARFLEET_DROP_PERCENT"), std::string::npos);
    }
  }
  setenv("SONARFLEET_DROP_PERCENT", "20", 1);
  setenv("SONARFLEET_DROP_SEED", "-3", 1);
  EXPECT_FALSE(MessageDropOptionsFromEnvironment());
  unsetenv("SONARFLEET_DROP_PERCENT");
  unsetenv("SONARFLEET_DROP_SEED");
  o = MessageDropOptionsFromEnvironment();
  ASSERT_TRUE(o);
  EXPECT_EQ(o->percent, 0.0);
}

}  // namespace
}  // namespace sonarfleet::bridge
