#include "sim/engine/fleet_simulator.h"

#include <gtest/gtest.h>

#include <cmath>

namespace sonarfleet::sim {
namespace {

// A 10 x 6 m room with 0.1 m thick walls at 5 cm resolution, two robots facing +x.
World MakeRoom(int num_robots = 2) {
  grid::GridGeometry g;
  g.resolution_m = 0.05;
  g.width = 200;
  g.height = 120;
  World w;
  w.name = "room";
  w.map = grid::OccupancyGrid(g);
  for (int cy = 0; cy < g.height; ++cy)
    for (int cx = 0; cx < g.width; ++cx) {
      const bool wall = cx < 2 || cy < 2 || cx >= g.width - 2 || cy >= g.height - 2;
      w.map.SetProbability(cx, cy, wall ? 0.99 : 0.01);
    }
  robot::RobotModel m;
  m.name = "test";
  m.radius_m = 0.17;
  m.slip_std_fraction = 0.0;
  for (int i = 0; i < 8; ++i) {
    const double a = i * M_PI / 4;
    m.sonar.mounts.push_back({i, {0.15 * std::cos(a), 0.15 * std::sin(a), a}, i % 2});
  }
  for (int i = 0; i < num_robots; ++i) {
    WorldRobot r;
    r.id = "r" + std::to_string(i);
    r.model_name = "test";
    r.nominal = m;
    r.truth = m;
    r.start = {2.0, 1.5 + 1.5 * i, 0.0};
    w.robots.push_back(r);
  }
  return w;
}

FleetSimulatorOptions Options() {
  FleetSimulatorOptions o;
  o.seed = 7;
  return o;
}

void Drive(FleetSimulator& sim, double seconds, const kinematics::Twist& cmd0, StepOutput* all = nullptr) {
  StepOutput out;
  const int steps = static_cast<int>(std::lround(seconds / 0.01));
  for (int k = 0; k < steps; ++k) {
    sim.SetCommand(0, cmd0);
    out.Clear();
    sim.Step(&out);
    if (all) {
      all->odometry.insert(all->odometry.end(), out.odometry.begin(), out.odometry.end());
      all->sonar.insert(all->sonar.end(), out.sonar.begin(), out.sonar.end());
      all->ground_truth.insert(all->ground_truth.end(), out.ground_truth.begin(), out.ground_truth.end());
      all->events.insert(all->events.end(), out.events.begin(), out.events.end());
    }
  }
}

TEST(FleetSimulator, StraightDriveMatchesCommandWithinAccelerationRamp) {
  FleetSimulator sim(MakeRoom(), Options());
  Drive(sim, 2.0, {0.4, 0.0});
  // Accelerating at 1 m/s^2 to 0.4 m/s takes 0.4 s (0.08 m); then 1.6 s at speed.
  const double expected = 0.08 + 0.4 * 1.6;
  EXPECT_NEAR(sim.state(0).pose.x - 2.0, expected, 0.01);
  EXPECT_NEAR(sim.state(0).pose.y, 1.5, 1e-6);
  EXPECT_NEAR(sim.state(1).pose.x, 2.0, 1e-9) << "robot without commands must not move";
}

TEST(FleetSimulator, OdometryUsesNominalKinematicsSoWrongRadiiShowUp) {
  World w = MakeRoom(1);
  w.robots[0].truth.kinematics.wheel_radius_left_m *= 1.05;
  w.robots[0].truth.kinematics.wheel_radius_right_m *= 1.05;
  FleetSimulator sim(std::move(w), Options());
  StepOutput all;
  Drive(sim, 3.0, {0.3, 0.0}, &all);
  ASSERT_FALSE(all.odometry.empty());
  const double odom_x = all.odometry.back().second.pose.x;
  const double true_dx = sim.state(0).pose.x - 2.0;
  // The true wheels are 5% larger: the robot travels 5% further than its odometry says.
  EXPECT_NEAR(true_dx / odom_x, 1.05, 0.005);
}

TEST(FleetSimulator, EncoderTicksAreQuantized) {
  FleetSimulator sim(MakeRoom(1), Options());
  StepOutput all;
  Drive(sim, 1.0, {0.2, 0.5}, &all);
  ASSERT_FALSE(all.odometry.empty());
  const auto& m = all.odometry.back().second;
  const double rad_per_tick = 2 * M_PI / m.ticks_per_revolution;
  EXPECT_NEAR(m.left_ticks * rad_per_tick, sim.state(0).wheel_angle_left_rad, rad_per_tick);
  EXPECT_NEAR(m.right_ticks * rad_per_tick, sim.state(0).wheel_angle_right_rad, rad_per_tick);
  EXPECT_GT(m.right_ticks, m.left_ticks) << "turning left: the right wheel turns more";
}

TEST(FleetSimulator, WallCollisionStopsTheRobotAndIsReportedOnce) {
  FleetSimulator sim(MakeRoom(1), Options());
  StepOutput all;
  Drive(sim, 30.0, {0.5, 0.0}, &all);
  const double wall_x = 10.0 - 0.1;
  // Contact may press in by at most the simulator's 5 mm penetration allowance.
  EXPECT_LE(sim.state(0).pose.x, wall_x - 0.17 + 0.005 + 1e-6);
  EXPECT_GE(sim.state(0).pose.x, wall_x - 0.17 - 0.03);
  int collisions = 0;
  for (const auto& e : all.events) collisions += e.type == SimEvent::Type::kCollisionWall;
  EXPECT_EQ(collisions, 1);
  EXPECT_TRUE(sim.state(0).in_collision);
}

TEST(FleetSimulator, GlassIsSolidThoughTheLaserSeesThroughIt) {
  World w = MakeRoom(1);
  w.glass.push_back({{4.0, 0.0}, {4.0, 6.0}, false});  // across the room, 2 m ahead
  FleetSimulator sim(std::move(w), Options());
  Drive(sim, 15.0, {0.4, 0.0});
  EXPECT_LE(sim.state(0).pose.x, 4.0 - 0.17 + 0.005 + 1e-6);
  EXPECT_GE(sim.state(0).pose.x, 4.0 - 0.17 - 0.03);
  EXPECT_TRUE(sim.state(0).in_collision);
}

TEST(FleetSimulator, RobotRobotCollision) {
  World w = MakeRoom(2);
  w.robots[1].start = {3.0, 1.5, 0.0};  // 1 m ahead of r0
  FleetSimulator sim(std::move(w), Options());
  StepOutput all;
  Drive(sim, 5.0, {0.4, 0.0}, &all);
  const double gap = sim.state(1).pose.x - sim.state(0).pose.x;
  EXPECT_GE(gap, 0.34 - 1e-6);
  EXPECT_LE(gap, 0.34 + 0.03);
  bool seen = false;
  for (const auto& e : all.events) seen |= e.type == SimEvent::Type::kCollisionRobot && e.other_robot == 1;
  EXPECT_TRUE(seen);
}

TEST(FleetSimulator, WatchdogStopsARobotWhoseCommandsStop) {
  FleetSimulator sim(MakeRoom(1), Options());
  Drive(sim, 1.0, {0.3, 0.0});
  StepOutput out, all;
  for (int k = 0; k < 200; ++k) {  // 2 s without commands
    out.Clear();
    sim.Step(&out);
    all.events.insert(all.events.end(), out.events.begin(), out.events.end());
  }
  EXPECT_EQ(sim.state(0).twist.v_mps, 0.0);
  bool stopped = false;
  for (const auto& e : all.events) stopped |= e.type == SimEvent::Type::kWatchdogStop;
  EXPECT_TRUE(stopped);
}

TEST(FleetSimulator, RejectsNonFiniteCommands) {
  FleetSimulator sim(MakeRoom(1), Options());
  EXPECT_FALSE(sim.SetCommand(0, {std::nan(""), 0.0}));
  EXPECT_FALSE(sim.SetCommand(0, {0.0, INFINITY}));
  EXPECT_TRUE(sim.SetCommand(0, {0.1, 0.0}));
}

TEST(FleetSimulator, SonarGroupsFireAlternatelyAtTheConfiguredRate) {
  FleetSimulator sim(MakeRoom(1), Options());
  StepOutput all;
  Drive(sim, 1.0, {0.0, 0.0}, &all);
  // group_period 25 ms: 40 group firings per second, 4 sonars each.
  EXPECT_NEAR(static_cast<double>(all.sonar.size()), 40.0, 1.0);
  for (size_t k = 0; k < all.sonar.size(); ++k) {
    const auto& scan = all.sonar[k].second;
    ASSERT_EQ(scan.readings.size(), 4u);
    for (const auto& r : scan.readings) EXPECT_EQ(r.index % 2, static_cast<int>(k % 2));
  }
  // The front sonar (index 0) sits at x = 2.15 facing a wall whose surface is at 9.9 m:
  // beyond max range -> no echo; the right one (index 6) faces the wall at y = 0.1,
  // 1.25 m away from the sensor.
  // Allow the model's one-off outliers (1% of echoes): at most 3 of the 20 readings.
  int front_echoes = 0, right_off = 0;
  for (const auto& [i, scan] : all.sonar)
    for (const auto& r : scan.readings) {
      if (r.index == 0) front_echoes += r.status == sensors::SonarStatus::kValid;
      if (r.index == 6 && r.status == sensors::SonarStatus::kValid) right_off += std::abs(r.range_m - 1.25) > 0.1;
    }
  EXPECT_EQ(front_echoes, 0);
  EXPECT_LE(right_off, 3);
}

TEST(FleetSimulator, SameSeedSameRun) {
  auto run = [](uint64_t seed) {
    FleetSimulatorOptions o;
    o.seed = seed;
    World w = MakeRoom(2);
    for (auto& r : w.robots) r.truth.slip_std_fraction = 0.05;
    FleetSimulator sim(std::move(w), o);
    StepOutput all;
    Drive(sim, 2.0, {0.3, 0.4}, &all);
    double sum = 0;
    for (const auto& [i, s] : all.sonar)
      for (const auto& r : s.readings) sum += r.range_m;
    return std::make_pair(sim.state(0).pose.x, sum);
  };
  EXPECT_EQ(run(3), run(3));
  EXPECT_NE(run(3), run(4));
}

}  // namespace
}  // namespace sonarfleet::sim
