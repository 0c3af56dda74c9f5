#pragma once
// A covering drive through a world for mapping experiments: one robot turns on the spot
// where it starts (navigation::LookAround), then visits goals on a
// regular lattice over the free space (nearest unvisited first), driven by the navigator
// fed with the TRUE pose (what is measured is the mapping, not the driving), and every
// sonar scan, laser scan and true pose is recorded. Pure: runs the engine in-process on
// sim time.
#include <cstdint>
#include <vector>

#include "core/mapping/trajectory.h"
#include "core/navigation/look_around.h"
#include "core/navigation/navigator.h"
#include "sim/engine/world.h"

namespace sonarfleet::sim {

struct CoverageRunOptions {
  uint64_t seed = 1;
  double goal_spacing_m = 1.5;    // lattice of goals
  double goal_clearance_m = 0.35; // only lattice points this far from any wall (sonar view)
  double goal_timeout_s = 90.0;   // give up a goal after this long
  double max_sim_time_s = 6000.0;
  navigation::LookAroundOptions look_around;  // a turn on the spot before the first goal
  navigation::NavigatorOptions navigator;
};

struct CoverageRunResult {
  std::vector<sensors::SonarScan> sonar;
  std::vector<sensors::LaserScan> laser;
  std::vector<geometry::StampedPose> truth;  // 50 Hz
  std::vector<sensors::OdometryMeasurement> odometry;  // encoder ticks + nominal dead reckoning
  int goals = 0, goals_reached = 0, goals_failed = 0, collisions = 0;
  double distance_m = 0.0, sim_time_s = 0.0;
};

// Drives `robot` (which replaces the world's robots; its start is used) through `world`.
CoverageRunResult RunCoverage(const World& world, const WorldRobot& robot, const CoverageRunOptions& options);

}  // namespace sonarfleet::sim
