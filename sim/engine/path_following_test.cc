// Closed-loop path following in the simulated classroom: regulated pure pursuit plus
// sonar avoidance plus the stuck detector, driving the pure simulator in-process at the
// lockstep control rate (20 Hz). The pose estimate is the simulator's ground truth
// (localization is not under test here); the current twist is what odometry reports;
// the obstacles are seen through the simulated sonars only (noise, dropouts, outliers).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "core/control/path_follower.h"
#include "core/control/sonar_avoidance.h"
#include "core/control/stuck_detector.h"
#include "core/grid/distance_field.h"
#include "sim/engine/fleet_simulator.h"

namespace sonarfleet::sim {
namespace {

constexpr int kStepsPerTick = 5;  // 10 ms physics steps per 50 ms control tick
constexpr double kTickS = 0.05;
constexpr double kMapRadiusM = 1.2;  // map obstacles handed to the avoidance for go-arounds

// The classroom with only the robots given (id, start); the others are removed so that
// they stand neither on the test paths nor in the way.
World Classroom(const std::vector<std::pair<std::string, geometry::Pose2>>& robots) {
  auto world = LoadWorld(ResolveWorldPath("classroom"), {DefaultRobotsDir()});
  EXPECT_TRUE(world.ok()) << world.error();
  std::vector<WorldRobot> kept;
  for (const auto& [id, start] : robots)
    for (const WorldRobot& r : world->robots)
      if (r.id == id) {
        kept.push_back(r);
        kept.back().start = start;
      }
  EXPECT_EQ(kept.size(), robots.size());
  world->robots = kept;
  return std::move(*world);
}

double DistanceToSegment(const Eigen::Vector2d& p, const sensors::Segment& s) {
  const Eigen::Vector2d e = s.b - s.a;
  const double t = e.squaredNorm() > 0 ? std::clamp((p - s.a).dot(e) / e.squaredNorm(), 0.0, 1.0) : 0.0;
  return (p - (s.a + t * e)).norm();
}

// Smallest clearance (walls, glass, table tops) along a polyline, sampled every 2 cm:
// checks that a hand-written test path really is collision-free.
double PathClearance(const World& world, const std::vector<geometry::Pose2>& path) {
  grid::DistanceFieldOptions df;
  df.unknown_is_occupied = true;
  const grid::DistanceField field(world.map, df);
  double clearance = HUGE_VAL;
  for (size_t i = 0; i + 1 < path.size(); ++i) {
    const Eigen::Vector2d a = path[i].translation(), b = path[i + 1].translation();
    const int n = std::max(1, static_cast<int>((b - a).norm() / 0.02));
    for (int k = 0; k <= n; ++k) {
      const Eigen::Vector2d p = a + (b - a) * (static_cast<double>(k) / n);
      // The field is between cell centres; the surface is half a cell nearer.
      clearance = std::min(clearance, field.At(p) - 0.5 * world.map.geometry().resolution_m);
      for (const auto& s : world.glass) clearance = std::min(clearance, DistanceToSegment(p, s));
      for (const auto& s : world.tables) clearance = std::min(clearance, DistanceToSegment(p, s));
    }
  }
  return clearance;
}

struct RunLog {
  std::vector<SimEvent> events;  // of robot 0
  bool arrived = false;
  double arrive_time_s = -1.0;
  bool ever_blocked = false;
  double max_x_m = -HUGE_VAL;  // of robot 0, true
  bool ever_stopped_by_obstacle = false;
  bool ever_went_around = false;
  bool ever_off_path = false;
  bool ever_stuck = false;
  double gap_at_first_blocked_m = -1.0;  // footprint gap to robot 1 when blocked was first reported
  double speed_at_first_blocked_mps = -1.0;
  double min_gap_m = HUGE_VAL;  // footprint gap to robot 1 over the run
  double max_abs_v_mps = 0.0, max_abs_omega_radps = 0.0;
  double max_dv_mps = 0.0, max_domega_radps = 0.0;  // command minus the odometry twist, per tick
  int num_collisions() const {
    int n = 0;
    for (const SimEvent& e : events)
      n += e.type == SimEvent::Type::kCollisionWall || e.type == SimEvent::Type::kCollisionRobot;
    return n;
  }
};

// Robot 0 follows `path` with the whole stack for at most max_s; any other robot stands.
RunLog Follow(FleetSimulator& sim, const std::vector<geometry::Pose2>& path, double max_s,
              const control::PathFollowerOptions& follow_options = {},
              const control::SonarAvoidanceOptions& avoid_options = {}) {
  const robot::RobotModel& model = sim.world().robots[0].nominal;
  control::PathFollower follower(follow_options, model.limits);
  control::SonarAvoidance avoidance(avoid_options, model);
  control::StuckDetector stuck(control::StuckDetectorOptions{});
  EXPECT_TRUE(follower.SetPath(path));
  RunLog log;
  StepOutput out;
  geometry::Pose2 pose = sim.state(0).pose;  // the first ground truth arrives with the first step
  geometry::Pose2 odom_pose;
  kinematics::Twist current;
  const double contact_m = sim.num_robots() > 1 ? model.radius_m + sim.world().robots[1].truth.radius_m : 0.0;
  for (int tick = 0; tick < static_cast<int>(max_s / kTickS); ++tick) {
    const int64_t utime = sim.utime();
    const control::FollowResult f = follower.Compute(pose, current, kTickS);
    const geometry::Pose2 map_to_base = pose.Inverse();
    const control::AvoidanceResult a =
        avoidance.Filter(utime,
                         {f.twist, current, map_to_base * f.lookahead_map, map_to_base * f.progress_point_map,
                          odom_pose, control::MapObstaclesNear(sim.world().map, pose, kMapRadiusM)},
                         kTickS);
    const kinematics::Twist cmd = a.twist;
    stuck.Update(utime, cmd, odom_pose);

    log.ever_off_path = log.ever_off_path || f.status == control::FollowStatus::kOffPath;
    log.ever_stuck = log.ever_stuck || stuck.stuck();
    log.ever_stopped_by_obstacle =
        log.ever_stopped_by_obstacle || a.state == control::AvoidanceState::kStopped;
    log.ever_went_around = log.ever_went_around || a.state == control::AvoidanceState::kGoingAround;
    if (sim.num_robots() > 1) {
      const double gap =
          (sim.state(1).pose.translation() - sim.state(0).pose.translation()).norm() - contact_m;
      log.min_gap_m = std::min(log.min_gap_m, gap);
      if (a.blocked && !log.ever_blocked) {
        log.gap_at_first_blocked_m = gap;
        log.speed_at_first_blocked_mps = std::abs(sim.state(0).twist.v_mps);
      }
    }
    log.ever_blocked = log.ever_blocked || a.blocked;
    log.max_x_m = std::max(log.max_x_m, sim.state(0).pose.x);
    log.max_abs_v_mps = std::max(log.max_abs_v_mps, std::abs(cmd.v_mps));
    log.max_abs_omega_radps = std::max(log.max_abs_omega_radps, std::abs(cmd.omega_radps));
    log.max_dv_mps = std::max(log.max_dv_mps, std::abs(cmd.v_mps - current.v_mps));
    log.max_domega_radps = std::max(log.max_domega_radps, std::abs(cmd.omega_radps - current.omega_radps));
    if (std::getenv("SONARFLEET_TRACE") && tick % 5 == 0)  // SONARFLEET_TRACE=1: the run at 4 Hz
      std::printf(
          "t %5.2f x %6.3f y %6.3f th %6.3f v %5.3f w %6.3f follow %s avoid %s%s free %.2f gap %.3f xte "
          "%.2f\n",
          tick * kTickS, pose.x, pose.y, pose.theta, cmd.v_mps, cmd.omega_radps, control::ToString(f.status),
          control::ToString(a.state), a.blocked ? " BLOCKED" : "", std::min(a.free_distance_m, 9.99),
          log.min_gap_m, f.cross_track_error_m);
    if (f.status == control::FollowStatus::kArrived && cmd.v_mps == 0.0 && cmd.omega_radps == 0.0) {
      log.arrived = true;
      log.arrive_time_s = tick * kTickS;
      break;
    }

    for (int k = 0; k < kStepsPerTick; ++k) {
      sim.SetCommand(0, cmd);
      for (int j = 1; j < sim.num_robots(); ++j) sim.SetCommand(j, {});
      out.Clear();
      sim.Step(&out);
      for (const auto& [i, scan] : out.sonar)
        if (i == 0) avoidance.OnSonar(scan);
      for (const auto& [i, odom] : out.odometry)
        if (i == 0) {
          current = {odom.v_mps, odom.omega_radps};
          odom_pose = odom.pose;
        }
      for (const auto& [i, truth] : out.ground_truth)
        if (i == 0) pose = truth.pose;
      for (const SimEvent& e : out.events)
        if (e.robot == 0) log.events.push_back(e);
    }
  }
  return log;
}

FleetSimulatorOptions SimOptions() {
  FleetSimulatorOptions o;
  o.seed = 20240417;
  return o;
}

void ExpectWithinLimits(const RunLog& log, const kinematics::MotionLimits& l) {
  constexpr double kEps = 1e-9;
  EXPECT_LE(log.max_abs_v_mps, l.max_v_mps + kEps);
  EXPECT_LE(log.max_abs_omega_radps, l.max_omega_radps + kEps);
  // Every command is reachable from the twist the odometry reports within one tick.
  EXPECT_LE(log.max_dv_mps, l.max_accel_mps2 * kTickS + kEps);
  EXPECT_LE(log.max_domega_radps, l.max_alpha_radps2 * kTickS + kEps);
}

// From the front (north-west) of the classroom down the aisle between desk rows 2 and 3,
// round the back and along the aisle between rows 1 and 2 to the crossing in front of
// the second column. Aisles are 1.1 m wide between the desk tops (the sonars see the
// tops, the map only the legs).
std::vector<geometry::Pose2> DeskPath() {
  return {{0.9, 6.4, 0.0}, {2.8, 5.15, 0.0}, {9.5, 5.15, 0.0}, {9.5, 2.85, 0.0}, {4.5, 2.85, M_PI}};
}

TEST(PathFollowingTest, FollowsAPathBetweenTheDesksToTheGoalWithoutCollisions) {
  FleetSimulator sim(Classroom({{"r0", {0.9, 6.4, 0.0}}}), SimOptions());
  const auto path = DeskPath();
  // The path keeps the footprint (0.17 m) plus 0.3 m off everything, desk tops included.
  ASSERT_GT(PathClearance(sim.world(), path), sim.world().robots[0].nominal.radius_m + 0.3);
  control::PathFollowerOptions fo;
  fo.yaw_goal_tolerance_rad = 0.1;
  const RunLog log = Follow(sim, path, 120.0, fo);
  ASSERT_TRUE(log.arrived);
  EXPECT_EQ(log.num_collisions(), 0);
  EXPECT_FALSE(log.ever_off_path);
  EXPECT_FALSE(log.ever_blocked) << "desks beside an aisle are not in the swept path";
  EXPECT_FALSE(log.ever_stuck);
  ExpectWithinLimits(log, sim.world().robots[0].nominal.limits);
  // Arrived within the tolerance: the follower checks it on the ground-truth pose; after
  // that the robot brakes from at most min_approach_v (5 cm/s): v dt + v^2 / (2 a) < 4 mm.
  const geometry::Pose2& end = sim.state(0).pose;
  EXPECT_LT(std::hypot(end.x - 4.5, end.y - 2.85), fo.xy_goal_tolerance_m + 0.004);
  EXPECT_LT(std::abs(geometry::NormalizeAngle(end.theta - M_PI)), *fo.yaw_goal_tolerance_rad);
  // 16.3 m at 0.4 m/s is 41 s; corners, the start and the approach take some more.
  EXPECT_LT(log.arrive_time_s, 70.0);
}

// The open front of the classroom, x in [0, 3.4], y in [4.8, 8] (whiteboard wall west,
// teacher's desk south, first desk row east): along y = 6.4 from the west wall towards the
// desks, with robot r4 standing on the path; 1.4 m free on either side of it.
std::vector<geometry::Pose2> FrontPath() { return {{0.5, 6.4, 0.0}, {2.9, 6.4, 0.0}}; }

TEST(PathFollowingTest, StopsShortOfARobotOnThePathReportsBlockedThenGoesAround) {
  FleetSimulator sim(Classroom({{"r0", {0.5, 6.4, 0.0}}, {"r4", {1.7, 6.4, M_PI / 2}}}), SimOptions());
  const auto path = FrontPath();
  ASSERT_GT(PathClearance(sim.world(), path), sim.world().robots[0].nominal.radius_m + 0.3);
  const control::SonarAvoidanceOptions ao;
  const RunLog log = Follow(sim, path, 90.0, {}, ao);
  EXPECT_TRUE(log.ever_stopped_by_obstacle);
  ASSERT_TRUE(log.ever_blocked);
  EXPECT_TRUE(log.ever_went_around);
  // When blocked is first reported the robot stands still, short of the other robot by
  // the stop distance plus the safety margin (0.15 m), less the sonar's range error
  // (3 mm + 0.4 % at 0.15 m: 5 sigma < 2 cm) and the cone's geometry (the echo of a
  // disc 15 deg off the axis is placed on the axis: 0.32 m (1 - cos 15 deg) = 1 cm).
  EXPECT_LT(log.speed_at_first_blocked_mps, 1e-6);
  EXPECT_GT(log.gap_at_first_blocked_m, ao.stop_distance_m + ao.safety_margin_m - 0.03);
  EXPECT_LT(log.gap_at_first_blocked_m, ao.stop_distance_m + ao.safety_margin_m + 0.05);
  // It never touches the other robot and hits nothing.
  EXPECT_GT(log.min_gap_m, 0.0);
  EXPECT_EQ(log.num_collisions(), 0);
  EXPECT_FALSE(log.ever_stuck);
  ExpectWithinLimits(log, sim.world().robots[0].nominal.limits);
  // ... and gets past it to the goal.
  ASSERT_TRUE(log.arrived);
  const geometry::Pose2& end = sim.state(0).pose;
  EXPECT_LT(std::hypot(end.x - 2.9, end.y - 6.4), control::PathFollowerOptions{}.xy_goal_tolerance_m + 0.004);
}

TEST(PathFollowingTest, BlockedInANarrowAisleItWaitsWithoutTouching) {
  // Robot r3 stands where the aisle between desk columns 2 and 3 leaves the crossing in
  // front of desk row 2: 0.38 m is left on either side between it and the desk tops, less
  // than the 0.34 m footprint plus the 0.1 m a go-around keeps to each side. The go-around
  // searches the crossing for a way (with the map's desk legs as well as the echoes) and
  // finds none; it keeps reporting blocked (a replanner would take over; this test does not
  // replan) and touches nothing.
  FleetSimulator sim(Classroom({{"r0", {2.8, 5.15, 0.0}}, {"r3", {5.0, 5.15, 0.0}}}), SimOptions());
  const std::vector<geometry::Pose2> path{{2.8, 5.15, 0.0}, {9.5, 5.15, 0.0}};
  const control::SonarAvoidanceOptions ao;
  const RunLog log = Follow(sim, path, ao.blocked_time_s + ao.go_around_max_s + 15.0, {}, ao);
  EXPECT_FALSE(log.arrived);
  EXPECT_TRUE(log.ever_blocked);
  EXPECT_LT(log.max_x_m, 5.0) << "never got past the other robot";
  EXPECT_GT(log.min_gap_m, 0.0);
  EXPECT_EQ(log.num_collisions(), 0);
  EXPECT_GT(log.gap_at_first_blocked_m, ao.stop_distance_m + ao.safety_margin_m - 0.03);
}

TEST(PathFollowingTest, StuckDetectorFiresWhenPushedAgainstAWall) {
  // Driven straight at the west wall with the avoidance bypassed (as a robot would be by a
  // bumper-less obstacle the sonars miss): the simulator stops it at contact, the wheels
  // stop turning, the odometry stands still while the command keeps asking for 0.3 m/s.
  FleetSimulator sim(Classroom({{"r0", {0.8, 6.4, M_PI}}}), SimOptions());
  const control::StuckDetectorOptions so;
  control::StuckDetector stuck(so);
  StepOutput out;
  geometry::Pose2 odom_pose;
  double contact_s = -1.0, stuck_s = -1.0;
  for (int tick = 0; tick < static_cast<int>(10.0 / kTickS) && stuck_s < 0; ++tick) {
    const double t = tick * kTickS;
    if (stuck.Update(sim.utime(), {0.3, 0.0}, odom_pose)) stuck_s = t;
    for (int k = 0; k < kStepsPerTick; ++k) {
      sim.SetCommand(0, {0.3, 0.0});
      out.Clear();
      sim.Step(&out);
      for (const auto& [i, odom] : out.odometry) odom_pose = odom.pose;
      for (const SimEvent& e : out.events)
        if (e.type == SimEvent::Type::kCollisionWall && contact_s < 0) contact_s = sim.utime() * 1e-6;
    }
  }
  ASSERT_GE(contact_s, 0.0) << "never reached the wall";
  ASSERT_GE(stuck_s, 0.0);
  // Not before the contact, and one window after the last progress: the last
  // min_translation (5 cm) before the wall took 5 / 30 s at 0.3 m/s.
  EXPECT_GT(stuck_s, contact_s);
  EXPECT_LE(stuck_s, contact_s + so.window_s + 2 * kTickS);

  // The hint backs it off the wall: contact ends and the detector clears.
  const control::RecoveryHint hint = stuck.Hint();
  EXPECT_LT(hint.backup.v_mps, 0.0);
  for (int tick = 0; tick * kTickS < hint.duration_s() + 0.5; ++tick) {
    const kinematics::Twist cmd = hint.CommandAt(tick * kTickS);
    stuck.Update(sim.utime(), cmd, odom_pose);
    for (int k = 0; k < kStepsPerTick; ++k) {
      sim.SetCommand(0, cmd);
      out.Clear();
      sim.Step(&out);
      for (const auto& [i, odom] : out.odometry) odom_pose = odom.pose;
    }
  }
  EXPECT_FALSE(stuck.stuck());
  EXPECT_FALSE(sim.state(0).in_collision);
  EXPECT_GT(sim.state(0).pose.x - sim.world().robots[0].truth.radius_m, 0.1) << "backed off the wall";
}

}  // namespace
}  // namespace sonarfleet::sim
