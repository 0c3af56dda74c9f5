#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <map>
#include <set>

#include "core/grid/distance_field.h"

#include "core/navigation/navigator.h"
#include "sim/engine/fleet_simulator.h"

namespace sonarfleet::sim {
namespace {

// The navigator in the simulated classroom with the true pose as its estimate (the
// localizer is tested elsewhere): typed failures for bad goals, then a goal across the
// room reached without a collision.
class NavigatorClosedLoop : public ::testing::Test {
 protected:
  void SetUp() override {
    auto world = LoadWorld(ResolveWorldPath("classroom"), {DefaultRobotsDir()});
    ASSERT_TRUE(world.ok()) << world.error();
    world->robots.resize(1);
    world_ = std::move(*world);
  }
  World world_;
};

TEST_F(NavigatorClosedLoop, BadGoalsGetTypedFailures) {
  navigation::Navigator nav(SonarGroundTruthMap(world_), world_.robots[0].nominal, {}, 1);
  navigation::Goal g;
  std::string why;
  g.pose = {std::nan(""), 1.0, 0.0};
  EXPECT_EQ(nav.SetGoal(g, &why), navigation::NavFailure::kInvalidGoal);
  g.pose = {100.0, 100.0, 0.0};
  EXPECT_EQ(nav.SetGoal(g, &why), navigation::NavFailure::kGoalOutsideMap);
  EXPECT_FALSE(why.empty());
  // A pillar's centre (the world's map has it near x = 10.1, y = 4.6; any occupied cell
  // will do): find one.
  const auto& map = world_.map;
  bool found = false;
  for (int cy = 0; cy < map.height() && !found; ++cy)
    for (int cx = 0; cx < map.width() && !found; ++cx)
      if (map.IsOccupied(cx, cy)) {
        g.pose = {map.geometry().CellCenter(cx, cy).x(), map.geometry().CellCenter(cx, cy).y(), 0.0};
        found = true;
      }
  ASSERT_TRUE(found);
  EXPECT_EQ(nav.SetGoal(g, &why), navigation::NavFailure::kGoalInObstacle);
  EXPECT_FALSE(nav.goal().has_value());
}

TEST_F(NavigatorClosedLoop, ReachesAGoalAcrossTheRoomWithoutCollisions) {
  const geometry::Pose2 start = world_.robots[0].start;
  navigation::Navigator nav(SonarGroundTruthMap(world_), world_.robots[0].nominal, {}, 1);
  FleetSimulator sim(world_, {});
  navigation::Goal goal;
  goal.id = "across";
  goal.pose = {10.5, 1.0, 0.0};
  goal.xy_tolerance_m = 0.2;
  ASSERT_EQ(nav.SetGoal(goal), navigation::NavFailure::kNone);
  StepOutput out;
  int collisions = 0;
  bool arrived = false;
  for (int step = 0; step < 20000 && !arrived; ++step) {  // 200 s
    if (step % 5 == 0) {
      localization::MclEstimate truth;
      truth.pose = sim.state(0).pose;
      truth.state = localization::MclState::kLocalized;
      const auto o = nav.Step(sim.utime(), truth, sim.state(0).twist, 0.05);
      ASSERT_NE(o.state, navigation::NavState::kFailed) << o.detail;
      arrived = o.state == navigation::NavState::kArrived;
      sim.SetCommand(0, o.twist);
    }
    out.Clear();
    sim.Step(&out);
    for (const auto& e : out.events)
      collisions += e.type == SimEvent::Type::kCollisionWall || e.type == SimEvent::Type::kCollisionRobot;
    for (const auto& [i, s] : out.sonar) nav.OnSonar(s);
    for (const auto& [i, m] : out.odometry) nav.OnOdometry(m);
  }
  EXPECT_TRUE(arrived);
  EXPECT_EQ(collisions, 0);
  EXPECT_LT((sim.state(0).pose.translation() - goal.pose.translation()).norm(), goal.xy_tolerance_m + 0.05);
  EXPECT_GT((start.translation() - goal.pose.translation()).norm(), 8.0) << "a real trip";
}

// Collisions while the navigator drives on a given estimate for `seconds` of sim time:
// `offset` (applied to the true pose) stands in for a wrong localization; a `state` other
// than kLocalized makes it explore to localize.
// With `lost_every_s` > 0 the estimate is lost, one desk row off, for the last 40 % of every
// such period (an audit re-seeding the filter at a look-alike); `fail_on_hit` false only counts.
int CollisionsDriving(const World& world, localization::MclState state, const geometry::Pose2& offset,
                      double seconds, uint64_t seed, const navigation::Goal* goal, double lost_every_s = 0.0,
                      const navigation::NavigatorOptions& options = {}, bool fail_on_hit = true) {
  navigation::Navigator nav(SonarGroundTruthMap(world), world.robots[0].nominal, options, seed);
  FleetSimulatorOptions sim_options;
  sim_options.seed = seed;
  FleetSimulator sim(world, sim_options);
  if (goal) {
    EXPECT_EQ(nav.SetGoal(*goal), navigation::NavFailure::kNone);
  }
  StepOutput out;
  int collisions = 0;
  const int steps = static_cast<int>(seconds / 0.01);
  for (int step = 0; step < steps; ++step) {
    if (step % 5 == 0) {
      localization::MclEstimate est;
      est.pose = offset * sim.state(0).pose;
      est.state = state;
      if (lost_every_s > 0 && std::fmod(sim.utime() * 1e-6, lost_every_s) > 0.6 * lost_every_s) {
        est.pose = geometry::Pose2(0.0, -2.3, 0.0) * est.pose;
        est.state = localization::MclState::kLost;
      }
      const auto o = nav.Step(sim.utime(), est, sim.state(0).twist, 0.05);
      sim.SetCommand(0, o.twist);
    }
    out.Clear();
    sim.Step(&out);
    for (const auto& e : out.events) {
      const bool hit = e.type == SimEvent::Type::kCollisionWall || e.type == SimEvent::Type::kCollisionRobot;
      collisions += hit;
      if (hit && fail_on_hit)
        ADD_FAILURE() << "seed " << seed << ": collision at t = " << sim.utime() * 1e-6 << " s, pose "
                      << sim.state(0).pose.x << " " << sim.state(0).pose.y << " " << sim.state(0).pose.theta;
    }
    for (const auto& [i, s] : out.sonar) nav.OnSonar(s);
    for (const auto& [i, m] : out.odometry) nav.OnOdometry(m);
  }
  return collisions;
}

// Not localized yet, the navigator explores on its sonars alone: it must not hit walls
// (it used to, in the fleet tests, whenever a robot lost its localization).
TEST_F(NavigatorClosedLoop, ExploresToLocalizeWithoutCollisions) {
  for (uint64_t seed = 1; seed <= 3; ++seed)
    EXPECT_EQ(CollisionsDriving(world_, localization::MclState::kGlobal, {}, 300.0, seed, nullptr), 0)
        << "seed " << seed;
}

// Falsely localized (0.6 m and 20 deg off), it follows a plan that runs through walls:
// the sonar avoidance must stop it before contact.
TEST_F(NavigatorClosedLoop, AWrongEstimateDoesNotDriveItIntoWalls) {
  navigation::Goal goal;
  goal.id = "across";
  goal.pose = {10.5, 1.0, 0.0};
  goal.xy_tolerance_m = 0.2;
  for (uint64_t seed = 1; seed <= 3; ++seed) {
    const geometry::Pose2 offset(0.6 * (seed == 2 ? -1 : 1), 0.4, 0.35 * (seed == 3 ? -1 : 1));
    EXPECT_EQ(CollisionsDriving(world_, localization::MclState::kLocalized, offset, 200.0, seed, &goal), 0)
        << "seed " << seed;
  }
}

// The exploring tests' seeded random starts (at least 0.3 m from the map's obstacles, so
// often next to desks): run k's start for each k in `runs`, the same whichever runs are asked.
std::map<int, geometry::Pose2> RandomFreeStarts(const World& world, const std::set<int>& runs) {
  grid::DistanceFieldOptions df_options;
  df_options.unknown_is_occupied = true;
  const grid::DistanceField clearance(SonarGroundTruthMap(world), df_options);
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> ux(0.3, 11.7), uy(0.3, 7.7), ut(-M_PI, M_PI);
  std::map<int, geometry::Pose2> starts;
  for (int run = 0; !runs.empty() && run <= *runs.rbegin(); ++run) {
    geometry::Pose2 start;
    do {
      const double x = ux(rng), y = uy(rng), theta = ut(rng);
      start = {x, y, theta};
    } while (clearance.At(start.translation()) < 0.3);
    if (runs.count(run)) starts[run] = start;
  }
  return starts;
}

// Exploring with a converging estimate, from free starts next to desks: the ring's cones
// leave blind wedges ahead of the body's edges, and a desk top's corner met at a slant
// echoes in none of them. These 13 of 1500 random 30 s runs hit a corner before the map's
// obstacles near the estimate counted (NavigatorOptions::explore_map_obstacles) and the
// echo trail aged only while moving (SonarAvoidanceOptions::echo_trail_s); all 1500 pass
// now (19 hit one before either change).
TEST_F(NavigatorClosedLoop, ExploringKeepsOffDeskCornersTheConesDoNotSee) {
  const std::set<int> hit_before = {11, 209, 213, 264, 298, 575, 677, 905, 934, 1118, 1134, 1334, 1415};
  for (const auto& [run, start] : RandomFreeStarts(world_, hit_before)) {
    World world = world_;
    world.robots[0].start = start;
    EXPECT_EQ(CollisionsDriving(world, localization::MclState::kConverging, {}, 30.0, 100 + run, nullptr), 0)
        << "run " << run << " from " << start.x << " " << start.y << " " << start.theta;
  }
}

// Random starts as above, the estimate lost to a look-alike one desk row off for 1.2 s of
// every 3 s: the last converging estimate's obstacles, carried along by the odometry, still
// count (NavigatorOptions::explore_map_memory_s). The demo's r3 hit a desk-top corner that
// way. Of 600 such runs one (275) hit a corner without the memory, none with it; since the
// wandering passes closer to what its diagonals hear only while the map guards it
// (WanderOptions::front_half_angle_deg), none of 800 hits with or without the memory, so the
// memory itself is tested in NavigatorExplore (core/navigation/navigator_test.cc). These are
// run 275 and the first six of the test above.
TEST_F(NavigatorClosedLoop, ExploringThroughLostSpellsKeepsOffDeskCorners) {
  for (const auto& [run, start] : RandomFreeStarts(world_, {11, 209, 213, 264, 275, 298, 575})) {
    World world = world_;
    world.robots[0].start = start;
    EXPECT_EQ(CollisionsDriving(world, localization::MclState::kConverging, {}, 30.0, 100 + run, nullptr, 3.0), 0)
        << "run " << run;
  }
}

// Exploring with a converging estimate in one of the office's look-alike small rooms
// (x 0.5-4.6, y 10.6-14.0: where localize-explore's run 0 wandered for 40 m and never
// localized): after explore_plan_after_s it plans to a far place, and leaves the room
// through its door without touching anything (14-26 s on these seeds; wandering only, with
// explore_plan_after_s 0: never in 90 s, 14 s, 74 s). Returns the first time (s) it was outside
// the room, -1 if never within `seconds`.
double SecondsToLeaveTheRoom(const navigation::NavigatorOptions& options, uint64_t seed, double seconds,
                             int* collisions, const Eigen::Vector2d& estimate_offset = Eigen::Vector2d::Zero()) {
  auto world = LoadWorld(ResolveWorldPath("office"), {DefaultRobotsDir()});
  EXPECT_TRUE(world.ok()) << world.error();
  world->robots.resize(1);
  world->robots[0].start = {2.5, 12.3, 0.5};
  navigation::Navigator nav(SonarGroundTruthMap(*world), world->robots[0].nominal, options, seed);
  FleetSimulatorOptions sim_options;
  sim_options.seed = seed;
  FleetSimulator sim(*world, sim_options);
  StepOutput out;
  *collisions = 0;
  for (int step = 0; step < static_cast<int>(seconds / 0.01); ++step) {
    if (step % 5 == 0) {
      localization::MclEstimate est;
      est.pose = sim.state(0).pose;
      est.pose.x += estimate_offset.x();
      est.pose.y += estimate_offset.y();
      est.state = localization::MclState::kConverging;
      sim.SetCommand(0, nav.Step(sim.utime(), est, sim.state(0).twist, 0.05).twist);
    }
    out.Clear();
    sim.Step(&out);
    for (const auto& e : out.events)
      *collisions += e.type == SimEvent::Type::kCollisionWall || e.type == SimEvent::Type::kCollisionRobot;
    for (const auto& [i, s] : out.sonar) nav.OnSonar(s);
    for (const auto& [i, m] : out.odometry) nav.OnOdometry(m);
    const Eigen::Vector2d p = sim.state(0).pose.translation();
    if (p.x() < 0.5 || p.x() > 4.6 || p.y() < 10.6 || p.y() > 14.0) return sim.utime() * 1e-6;
  }
  return -1.0;
}

TEST(NavigatorExploreByPlan, LeavesALookAlikeRoomThroughItsDoor) {
  for (uint64_t seed = 1; seed <= 3; ++seed) {
    int collisions = 0;
    const double left_s = SecondsToLeaveTheRoom({}, seed, 40.0, &collisions);
    EXPECT_GT(left_s, 0.0) << "seed " << seed << ": still in the room after 40 s";
    EXPECT_EQ(collisions, 0) << "seed " << seed;
  }
}

// The same with the estimate in the look-alike room next door (+4.95 m in y), as in that run:
// the path planned there leads out of the true room too (14-28 s on these seeds).
TEST(NavigatorExploreByPlan, LeavesTheRoomOnAnEstimateInTheRoomNextDoor) {
  const Eigen::Vector2d next_door(0.0, 4.95);  // the west offices are 4.95 m apart
  for (uint64_t seed = 1; seed <= 3; ++seed) {
    int collisions = 0;
    const double left_s = SecondsToLeaveTheRoom({}, seed, 40.0, &collisions, next_door);
    EXPECT_GT(left_s, 0.0) << "seed " << seed << ": still in the room after 40 s";
    EXPECT_EQ(collisions, 0) << "seed " << seed;
  }
}


}  // namespace
}  // namespace sonarfleet::sim
