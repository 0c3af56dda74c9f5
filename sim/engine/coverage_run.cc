#include "sim/engine/coverage_run.h"

#include "core/navigation/coverage_route.h"
#include "core/navigation/look_around.h"
#include "sim/engine/fleet_simulator.h"

namespace sonarfleet::sim {

CoverageRunResult RunCoverage(const World& world, const WorldRobot& robot, const CoverageRunOptions& o) {
  CoverageRunResult r;
  // Plan on what the robot would bump into: walls, glass and table tops.
  const grid::OccupancyGrid solid = SonarGroundTruthMap(world);
  navigation::CoverageRouteOptions ro;
  ro.goal_spacing_m = o.goal_spacing_m;
  ro.goal_clearance_m = o.goal_clearance_m;
  navigation::CoverageRoute route(solid, ro);
  r.goals = route.num_goals();

  World w = world;
  w.robots = {robot};
  FleetSimulatorOptions so;
  so.seed = o.seed;
  FleetSimulator sim(std::move(w), so);
  navigation::Navigator driver(solid, robot.nominal, o.navigator, o.seed + 303);

  // Nearest unvisited goal (straight-line) that the planner accepts.
  auto next_goal = [&](const Eigen::Vector2d& from) {
    for (;;) {
      const auto next = route.Next(from);
      if (!next) return false;
      navigation::Goal goal;
      goal.id = "cover";
      goal.pose = {next->x(), next->y(), 0.0};
      goal.xy_tolerance_m = 0.4;
      if (driver.SetGoal(goal) == navigation::NavFailure::kNone) return true;
      ++r.goals_failed;
    }
  };
  int64_t goal_utime = sim.utime();
  bool more = next_goal(robot.start.translation());
  navigation::LookAround look(o.look_around);
  bool looking = true;
  StepOutput out;
  for (int64_t step = 0; more; ++step) {
    if (sim.utime() * 1e-6 > o.max_sim_time_s) break;
    if (step % 5 == 0 && looking) {
      kinematics::Twist turn;
      looking = look.Step(sim.state(0).twist.omega_radps, 0.05, &turn);
      if (looking) sim.SetCommand(0, turn);
      goal_utime = sim.utime();
    }
    if (step % 5 == 0 && !looking) {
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
