// calibration-rig map end to end on a simulated log: the reference robot drives in the
// classroom, its sonar and laser scans go into an LCM log and its true poses into a
// trajectory file; the command must write a sonar map whose walls are where the world's
// are, the laser map, the OctoMap and the report, and reject bad input with a reason.
#include "calibration-rig/node/map_command.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <lcm/lcm-cpp.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "core/bridge/channels.h"
#include "core/bridge/sensor_conversions.h"
#include "core/bridge/testing/log_writer.h"
#include "core/common/testing/scratch_dir.h"
#include "core/io/map_io.h"
#include "core/io/octomap_bridge.h"
#include "sim/engine/fleet_simulator.h"

namespace sonarfleet::rig {
namespace {

struct Recording {
  std::string log, trajectory;
};

// 20 s of the reference robot turning slowly on the spot and creeping forward.
Recording Record(const testing_support::ScratchDir& dir) {
  auto world = sim::LoadWorld(sim::ResolveWorldPath("classroom"), {sim::DefaultRobotsDir()});
  EXPECT_TRUE(world.ok()) << world.error();
  const auto ref = sim::ReferenceRobot(world->robots.at(0).start);  // (0.9, 6.4), facing into the room
  EXPECT_TRUE(ref.ok()) << ref.error();
  world->robots = {*ref};
  sim::FleetSimulator sim(*world, {});
  Recording r{dir.Path("run.lcmlog"), dir.Path("trajectory.txt")};
  lcm::LogFile log(r.log, "w");
  std::ofstream traj(r.trajectory);
  traj << "# timestamp_s x_m y_m theta_rad\n";
  sim::StepOutput out;
  for (int step = 0; step < 2000; ++step) {
    sim.SetCommand(0, {0.05, 0.3});
    out.Clear();
    sim.Step(&out);
    for (const auto& [i, scan] : out.sonar) testing_support::WriteLogEvent(log, bridge::channels::Sonar("ref"), scan.utime, bridge::ToLcm(scan, "ref"));
    for (const auto& [i, scan] : out.laser) testing_support::WriteLogEvent(log, bridge::channels::Laser("ref"), scan.utime, bridge::ToLcm(scan, "ref"));
    for (const auto& [i, gt] : out.ground_truth) {
      char line[128];
      std::snprintf(line, sizeof(line), "%.6f %.5f %.5f %.6f\n", gt.utime * 1e-6, gt.pose.x, gt.pose.y, gt.pose.theta);
      traj << line;
    }
  }
  return r;
}

int RunCommand(std::vector<std::string> args) {
  args.insert(args.begin(), "map");
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  return RunMap(static_cast<int>(argv.size()), argv.data());
}

TEST(MapCommandTest, BuildsTheMapsFromALogAndATrajectory) {
  testing_support::ScratchDir dir("map_command_");
  const Recording rec = Record(dir);
  const std::string out = dir.Path("nav.yaml"), sonar_out = dir.Path("sonar.yaml"), laser = dir.Path("laser.yaml"),
                    bt = dir.Path("nav.bt"), report = dir.Path("report.json");
  ASSERT_EQ(RunCommand({"--log", rec.log, "--trajectory", rec.trajectory, "--robot", "ref", "--out", out, "--laser-out", laser,
                 "--sonar-out", sonar_out, "--octomap", bt, "--report", report}),
            0);
  // With laser scans in the log --out is the navigation map; --sonar-out the sonar map.
  const auto nav = io::LoadRosMap(out);
  ASSERT_TRUE(nav.ok()) << nav.error();
  EXPECT_EQ(nav->meta.format_version, io::kRosMapFormatVersion);
  const auto sonar = io::LoadRosMap(sonar_out);
  ASSERT_TRUE(sonar.ok()) << sonar.error();
  const auto laser_map = io::LoadRosMap(laser);
  ASSERT_TRUE(laser_map.ok()) << laser_map.error();
  ASSERT_TRUE(io::ReadBt(bt).ok());
  // The occupied cells of the sonar map must be near something solid in the world (as the
  // sonar sees it), within 3 cells. 20 s of circling leaves echo arcs that a longer drive
  // clears (78 % are near here; map-eval's full routes reach 83 % within ONE cell); 60 % is
  // the bar (not derived from a model: a sanity check that the map is where the world is).
  auto world = sim::LoadWorld(sim::ResolveWorldPath("classroom"), {sim::DefaultRobotsDir()});
  ASSERT_TRUE(world.ok());
  const grid::OccupancyGrid truth = sim::SonarGroundTruthMap(*world);
  for (const auto* map : {&sonar->grid, &nav->grid}) {
    const grid::OccupancyGrid& m = *map;
    int occupied = 0, near = 0;
    for (int cy = 0; cy < m.height(); ++cy)
      for (int cx = 0; cx < m.width(); ++cx) {
        if (!m.IsOccupied(cx, cy)) continue;
        ++occupied;
        const Eigen::Vector2d p = m.geometry().CellCenter(cx, cy);
        bool hit = false;
        for (int dy = -3; dy <= 3 && !hit; ++dy)
          for (int dx = -3; dx <= 3 && !hit; ++dx)
            hit = truth.StateAt(p + Eigen::Vector2d(dx, dy) * m.geometry().resolution_m) == grid::CellState::kOccupied;
        near += hit;
      }
    EXPECT_GT(occupied, 100);
    EXPECT_GT(near, 0.6 * occupied) << near << " of " << occupied << (map == &nav->grid ? " (navigation map)" : "");
  }
  std::ifstream in(report);
  std::stringstream text;
  text << in.rdbuf();
  EXPECT_NE(text.str().find("\"sonar_scans\": 801"), std::string::npos) << text.str();
  EXPECT_NE(text.str().find("\"no_pose\": 0"), std::string::npos) << text.str();
  EXPECT_NE(text.str().find("\"navigation_map\": true"), std::string::npos) << text.str();
  EXPECT_NE(text.str().find("\"passes\": 3"), std::string::npos) << text.str();
  // "map" counts the map written to --out (the navigation map), the sonar map's apart.
  auto count = [](const grid::OccupancyGrid& m) {
    int n = 0;
    for (int cy = 0; cy < m.height(); ++cy)
      for (int cx = 0; cx < m.width(); ++cx) n += m.IsOccupied(cx, cy);
    return n;
  };
  EXPECT_NE(text.str().find("\"occupied_cells\": " + std::to_string(count(nav->grid)) + ","), std::string::npos)
      << text.str();
  EXPECT_NE(text.str().find("\"sonar_map_occupied_cells\": " + std::to_string(count(sonar->grid)) + "}"),
            std::string::npos)
      << text.str();
}

TEST(MapCommandTest, RejectsBadUsageAndBadInputWithAReason) {
  testing_support::ScratchDir dir("map_command_bad_");
  const std::string traj = dir.Write("t.txt", "1.0 0 0 0\n1.1 0.1 0 0\n");
  const std::string out = dir.Path("m.yaml");
  EXPECT_EQ(RunCommand({"--trajectory", traj, "--robot", "ref", "--out", out}), 2);  // no --log
  EXPECT_EQ(RunCommand({"--log", "x", "--trajectory", traj, "--robot", "ref", "--out", out, "--colour", "red"}), 2);
  EXPECT_EQ(RunCommand({"--log", "x", "--trajectory", traj, "--robot", "bad_id", "--out", out}), 2);
  EXPECT_EQ(RunCommand({"--log", "x", "--trajectory", traj, "--robot", "ref", "--out", out, "--resolution", "nan"}), 2);
  EXPECT_EQ(RunCommand({"--log", "x", "--trajectory", traj, "--robot", "ref", "--out", out, "--arc-half-thickness", "0"}), 2);
  EXPECT_EQ(RunCommand({"--log", "x", "--trajectory", traj, "--robot", "ref", "--out", out, "--arc-support-window", "-1"}), 2);
  EXPECT_EQ(RunCommand({"--log", dir.Path("missing.lcmlog"), "--trajectory", traj, "--robot", "ref", "--out", out}), 1);
  EXPECT_EQ(RunCommand({"--log", "x", "--trajectory", dir.Write("bad.txt", "1 2 three 4\n"), "--robot", "ref", "--out", out}), 1);
  EXPECT_EQ(RunCommand({"--log", "x", "--trajectory", traj, "--robot", "ref", "--model", "no-such-model", "--out", out}), 1);
  // A log without the robot's sonar channel: nothing to map.
  {
    lcm::LogFile log(dir.Path("other.lcmlog"), "w");
    sensors::SonarScan scan;
    scan.utime = 1000000;
    testing_support::WriteLogEvent(log, bridge::channels::Sonar("r7"), scan.utime, bridge::ToLcm(scan, "r7"));
  }
  EXPECT_EQ(RunCommand({"--log", dir.Path("other.lcmlog"), "--trajectory", traj, "--robot", "ref", "--out", out}), 1);
  EXPECT_FALSE(std::ifstream(out).good());
}

}  // namespace
}  // namespace sonarfleet::rig
