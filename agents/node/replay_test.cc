#include "agents/node/replay.h"

#include <gtest/gtest.h>

#include <fstream>
#include <lcm/lcm-cpp.hpp>
#include <sstream>

#include "core/bridge/channels.h"
#include "core/bridge/sensor_conversions.h"
#include "core/bridge/testing/log_writer.h"
#include "core/common/testing/scratch_dir.h"
#include "core/control/wander.h"
#include "sim/engine/fleet_simulator.h"

namespace sonarfleet::agents {
namespace {

namespace ch = bridge::channels;

using testing_support::WriteLogEvent;

// Records 60 s of one wandering robot in the classroom (as lcm-logger would), then
// replays localization on it: the same result twice, and the truth found.
TEST(Replay, DeterministicGlobalLocalizationOnARecordedLog) {
  testing_support::ScratchDir dir("sonarfleet_replay_test_");
  auto world = sim::LoadWorld(sim::ResolveWorldPath("classroom"), {sim::DefaultRobotsDir()});
  ASSERT_TRUE(world.ok()) << world.error();
  world->robots.resize(1);
  const robot::RobotModel model = world->robots[0].nominal;
  const std::string id = world->robots[0].id;
  const grid::OccupancyGrid sonar_map = sim::SonarGroundTruthMap(*world);
  geometry::Pose2 final_truth;
  {
    lcm::LogFile log(dir.Path("run.lcmlog"), "w");
    ASSERT_TRUE(log.good());
    sim::FleetSimulator sim(*world, {});
    control::Wander wander({}, model.sonar.mounts, 5);
    sim::StepOutput out;
    for (int step = 0; step < 6000; ++step) {
      if (step % 5 == 0) sim.SetCommand(0, wander.Command(sim.utime()));
      out.Clear();
      sim.Step(&out);
      for (const auto& [i, s] : out.sonar) {
        wander.OnSonar(s);
        WriteLogEvent(log, ch::Sonar(id), s.utime, bridge::ToLcm(s, id));
      }
      for (const auto& [i, o] : out.odometry) {
        wander.OnOdometry(o);
        WriteLogEvent(log, ch::Odometry(id), o.utime, bridge::ToLcm(o, id));
      }
    }
    final_truth = sim.state(0).pose;
  }
  auto table = std::make_shared<const localization::SonarRangeTable>(sonar_map, model.sonar.model);
  localization::SonarLocalizerOptions options;
  auto a = ReplayLocalization(dir.Path("run.lcmlog"), id, table, model, options, 7, dir.Path("a.txt"));
  auto b = ReplayLocalization(dir.Path("run.lcmlog"), id, table, model, options, 7, dir.Path("b.txt"));
  ASSERT_TRUE(a.ok()) << a.error();
  ASSERT_TRUE(b.ok()) << b.error();
  auto slurp = [](const std::string& p) {
    std::ifstream in(p);
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
  };
  const std::string ta = slurp(dir.Path("a.txt"));
  EXPECT_EQ(ta, slurp(dir.Path("b.txt")));
  EXPECT_GT(a->updates, 100);
  EXPECT_GT(a->localized_updates, a->updates / 2);
  EXPECT_EQ(a->rejected.Total(), 0);
  // The last line: localized, near where the simulator left the robot.
  const std::string last = ta.substr(ta.find_last_of('\n', ta.size() - 2) + 1);
  double t, x, y, theta;
  int localized;
  ASSERT_EQ(std::sscanf(last.c_str(), "%lf %lf %lf %lf %d", &t, &x, &y, &theta, &localized), 5) << last;
  EXPECT_EQ(localized, 1);
  EXPECT_LT(std::hypot(x - final_truth.x, y - final_truth.y), 0.3);

  auto missing = ReplayLocalization(dir.Path("none.lcmlog"), id, table, model, options, 7, dir.Path("c.txt"));
  ASSERT_FALSE(missing.ok());
  EXPECT_NE(missing.error().find("none.lcmlog"), std::string::npos);
}

}  // namespace
}  // namespace sonarfleet::agents
