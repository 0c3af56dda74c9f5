#include "sim/engine/coverage_run.h"

#include <limits>

#include "core/grid/distance_field.h"
#include "sim/engine/fleet_simulator.h"

namespace sonarfleet::sim {

CoverageRunResult RunCoverage(const World& world, const WorldRobot& robot, const CoverageRunOptions& o) {
  CoverageRunResult r;
  // Plan on what the robot would bump into: walls, glass and table tops.
  const grid::OccupancyGrid solid = SonarGroundTruthMap(world);
  const grid::DistanceField clearance(solid, [] {
    grid::DistanceFieldOptions d;
    d.unknown_is_occupied = true;
    return d;
  }());
  const grid::GridGeometry& g = solid.geometry();
  std::vector<Eigen::Vector2d> goals;
  for (double y = g.origin.y + o.goal_spacing_m / 2; y < g.origin.y + g.height_m(); y += o.goal_spacing_m)
    for (double x = g.origin.x + o.goal_spacing_m / 2; x < g.origin.x + g.width_m(); x += o.goal_spacing_m)
      if (clearance.At({x, y}) >= o.goal_clearance_m) goals.emplace_back(x, y);
  r.goals = static_cast<int>(goals.size());
  std::vector<bool> visited(goals.size(), false);

  World w = world;
  w.robots = {robot};
  FleetSimulatorOptions so;
  so.seed = o.seed;
  FleetSimulator sim(std::move(w), so);
  navigation::Navigator driver(solid, robot.nominal, o.navigator, o.seed + 303);

  // Nearest unvisited goal (straight-line) that the planner accepts.
  auto next_goal = [&](const Eigen::Vector2d& from) {
    for (;;) {
      int best = -1;
      double best_d = std::numeric_limits<double>::infinity();
      for (size_t i = 0; i < goals.size(); ++i)
        if (!visited[i] && (goals[i] - from).norm() < best_d) best_d = (goals[i] - from).norm(), best = static_cast<int>(i);
      if (best < 0) return false;
      visited[best] = true;
      navigation::Goal goal;
      goal.id = "cover";
      goal.pose = {goals[best].x(), goals[best].y(), 0.0};
      goal.xy_tolerance_m = 0.4;
      if (driver.SetGoal(goal) == navigation::NavFailure::kNone) return true;
      ++r.goals_failed;
    }
  };
  int64_t goal_utime = sim.utime();
  bool more = next_goal(robot.start.translation());
  StepOutput out;
  for (int64_t step = 0; more; ++step) {
    if (sim.utime() * 1e-6 > o.max_sim_time_s) break;
    if (step % 5 == 0) {
      localization::MclEstimate truth;
      truth.pose = sim.state(0).pose;
      truth.state = localization::MclState::kLocalized;
      const auto nav = driver.Step(sim.utime(), truth, sim.state(0).twist, 0.05);
      const bool timed_out = (sim.utime() - goal_utime) * 1e-6 > o.goal_timeout_s;
      if (nav.state == navigation::NavState::kArrived || nav.state == navigation::NavState::kFailed || timed_out) {
        nav.state == navigation::NavState::kArrived ? ++r.goals_reached : ++r.goals_failed;
        driver.CancelGoal();
        more = next_goal(sim.state(0).pose.translation());
        goal_utime = sim.utime();
        sim.SetCommand(0, {});
      } else {
        sim.SetCommand(0, nav.twist);
      }
    }
    out.Clear();
    sim.Step(&out);
    for (const auto& e : out.events)
      r.collisions += e.type == SimEvent::Type::kCollisionWall || e.type == SimEvent::Type::kCollisionRobot;
    for (auto& [i, scan] : out.sonar) {
      driver.OnSonar(scan);
      r.sonar.push_back(std::move(scan));
    }
    for (const auto& [i, odom] : out.odometry) {
      driver.OnOdometry(odom);
      r.odometry.push_back(odom);
    }
    for (auto& [i, scan] : out.laser) r.laser.push_back(std::move(scan));
    for (const auto& [i, gt] : out.ground_truth)
      if (r.truth.empty() || gt.utime > r.truth.back().utime) r.truth.push_back({gt.utime, gt.pose});
  }
  r.distance_m = sim.state(0).distance_travelled_m;
  r.sim_time_s = sim.utime() * 1e-6;
  return r;
}

}  // namespace sonarfleet::sim
