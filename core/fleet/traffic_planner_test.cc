#include "core/fleet/traffic_planner.h"

#include <gtest/gtest.h>

#include <random>
#include <sstream>

#include "core/common/testing/test_grids.h"
#include "core/io/map_io.h"

namespace sonarfleet::fleet {
namespace {

using testing_support::RectRooms;

TrafficRequest Go(const std::string& id, Eigen::Vector2d from, std::optional<Eigen::Vector2d> to, int priority = 0,
                  int64_t since = 0) {
  TrafficRequest r;
  r.robot_id = id;
  r.position = from;
  r.goal = to;
  r.priority = priority;
  r.since_utime = since;
  return r;
}

// a and b from and to the given points (a is the older request).
std::vector<TrafficRequest> Pair(Eigen::Vector2d a_from, Eigen::Vector2d a_to, Eigen::Vector2d b_from,
                                 Eigen::Vector2d b_to) {
  return {Go("a", a_from, a_to, 0, 1), Go("b", b_from, b_to, 0, 2)};
}

int NodeAtStep(const RobotPlan& r, size_t t) { return r.nodes.empty() ? -1 : r.nodes[std::min(t, r.nodes.size() - 1)]; }

// No two robots on one node at a step, none swap nodes between two steps.
void ExpectConflictFree(const TrafficPlan& plan) {
  size_t len = 0;
  for (const auto& r : plan.robots) len = std::max(len, r.nodes.size());
  for (size_t t = 0; t <= len; ++t)
    for (size_t a = 0; a < plan.robots.size(); ++a)
      for (size_t b = a + 1; b < plan.robots.size(); ++b) {
        const auto& ra = plan.robots[a];
        const auto& rb = plan.robots[b];
        ASSERT_NE(NodeAtStep(ra, t), NodeAtStep(rb, t)) << ra.robot_id << " and " << rb.robot_id << " at step " << t;
        if (t > 0) {
          const bool swap = NodeAtStep(ra, t) == NodeAtStep(rb, t - 1) && NodeAtStep(rb, t) == NodeAtStep(ra, t - 1);
          ASSERT_FALSE(swap) << ra.robot_id << " and " << rb.robot_id << " swap at step " << t;
        }
      }
}

// Executes the plan with robots that are late at random (each step a robot moves on with
// probability p when its next waypoint is allowed): nobody may ever share a node with
// another, and everyone must get to the end of its route (no deadlock).
void ExpectArrives(const TrafficGraph& graph, const TrafficPlan& plan, size_t i, const Eigen::Vector2d& goal) {
  ASSERT_FALSE(plan.robots[i].nodes.empty());
  EXPECT_EQ(plan.robots[i].nodes.back(), graph.NodeAt(goal)) << plan.robots[i].robot_id;
}

// A map, its costmap and the traffic graph on it.
// The tests' positions are laid out on 0.5 m cells.
TrafficOptions HalfMetreCells() {
  TrafficOptions o;
  o.cell_m = 0.5;
  return o;
}
struct Scene {
  explicit Scene(const grid::OccupancyGrid& map) : costmap(map), graph(costmap, options) {}
  planning::Costmap costmap;
  TrafficOptions options = HalfMetreCells();
  TrafficGraph graph;
};


void ExpectRobustExecution(const Scene& scene, const TrafficPlan& plan, uint64_t seed) {
  const TrafficGraph& graph = scene.graph;
  TrafficExecution ex(graph, plan, scene.options);
  std::mt19937_64 rng(seed);
  std::bernoulli_distribution move_on(0.4);
  std::vector<int> at(ex.num_robots());
  for (size_t i = 0; i < ex.num_robots(); ++i) at[i] = plan.robots[i].nodes.empty() ? -1 : plan.robots[i].nodes[0];
  for (int tick = 0; tick < 5000; ++tick) {
    bool all_done = true;
    for (size_t i = 0; i < ex.num_robots(); ++i) {
      const int k = ex.progress(i);
      if (k >= static_cast<int>(ex.route(i).size())) continue;
      all_done = false;
      if (k < ex.Allowed(i) && move_on(rng)) {
        at[i] = ex.route(i)[k].node;
        ex.Observe(i, graph.Position(at[i]));
      }
    }
    for (size_t a = 0; a < at.size(); ++a)
      for (size_t b = a + 1; b < at.size(); ++b)
        ASSERT_TRUE(at[a] < 0 || at[a] != at[b]) << plan.robots[a].robot_id << " meets " << plan.robots[b].robot_id
                                                 << " at tick " << tick;
    if (all_done) return;
  }
  FAIL() << "deadlock: someone never reached the end of its route";
}

// Executes the plan with robots that drive as the agents do, in the plane: 0.1 m per tick
// straight at the next waypoint they have not entered (cutting the corner once within the
// entry radius, as the navigator's smoothed path does), each tick moving on with
// probability 0.4 when allowed; at the end of what is allowed (a hold point) a robot stops
// `hold_short_m` before the waypoint (the navigator stops as soon as it is within its
// tolerance). Returns "" when everyone got to the end of its route and no two robots ever
// came closer than contact_m (two robot radii), else what went wrong.
std::string DriveRoutes(const TrafficGraph& graph, const TrafficPlan& plan, const TrafficOptions& options,
                        double hold_short_m, uint64_t seed, double contact_m = 2 * 0.17) {
  TrafficExecution ex(graph, plan, options);
  std::mt19937_64 rng(seed);
  std::bernoulli_distribution move_on(0.4);
  const size_t n = ex.num_robots();
  std::vector<Eigen::Vector2d> p(n);
  for (size_t i = 0; i < n; ++i) p[i] = graph.Position(plan.robots[i].nodes.front());
  for (int tick = 0; tick < 20000; ++tick) {
    bool all_done = true;
    for (size_t i = 0; i < n; ++i) {
      const auto& route = ex.route(i);
      const int k = ex.progress(i);
      if (k >= static_cast<int>(route.size())) {
        // Arrived: on to the target (the last node), not gated.
        if (!route.empty()) {
          const Eigen::Vector2d d = route.back().position - p[i];
          if (d.norm() > 1e-9) p[i] += std::min(0.1, d.norm()) * d.normalized();
        }
        continue;
      }
      all_done = false;
      const int allowed = ex.Allowed(i);
      if (allowed == 0 || !move_on(rng)) continue;
      const bool holds = k >= allowed;  // entered all it may: creep to its hold point
      const Eigen::Vector2d target = route[holds ? allowed - 1 : k].position;
      const double stop = holds || k + 1 == allowed ? hold_short_m : 0.0;
      const Eigen::Vector2d d = target - p[i];
      const double step = std::min(0.1, d.norm() - stop);
      if (step > 1e-9) p[i] += step * d.normalized();
      ex.Observe(i, p[i]);
    }
    for (size_t a = 0; a < n; ++a)
      for (size_t b = a + 1; b < n; ++b)
        if ((p[a] - p[b]).norm() < contact_m) {
          std::ostringstream why;
          why << plan.robots[a].robot_id << " and " << plan.robots[b].robot_id << " touch at tick " << tick << " ("
              << p[a].transpose() << " / " << p[b].transpose() << ")";
          return why.str();
        }
    if (all_done) return "";
  }
  std::ostringstream why;
  why << "deadlock:";
  std::vector<int> waits_for(n);
  for (size_t i = 0; i < n; ++i) {
    waits_for[i] = ex.BlockedBy(i);
    if (ex.progress(i) < static_cast<int>(ex.route(i).size()))
      why << " " << plan.robots[i].robot_id << " at (" << p[i].transpose() << ") waits to enter waypoint "
          << ex.Allowed(i) << " of " << ex.route(i).size() << ";";
  }
  // The server detects this as a wait cycle (FindWaitCycle) and breaks it by a re-plan.
  why << " cycle:";
  for (size_t i : FindWaitCycle(waits_for)) why << " " << plan.robots[i].robot_id;
  return why.str();
}

// Plans, checks that the plan is conflict-free and that every robot planned gets to its goal.
TrafficPlan PlanAndCheck(const Scene& scene, const std::vector<TrafficRequest>& req) {
  const TrafficPlan plan = PlanTraffic(scene.graph, req, 0, scene.options);
  ExpectConflictFree(plan);
  for (size_t i = 0; i < req.size(); ++i)
    if (plan.robots[i].outcome == PlanOutcome::kPlanned) ExpectArrives(scene.graph, plan, i, *req[i].goal);
  return plan;
}

TEST(TrafficGraph, NodesOnFreeCellsAndEdgesOnlyWhereTheRobotFits) {
  // A 4 x 3 m room and a 0.7 m wide corridor (one robot) to a second room.
  const Scene sc(testing_support::TwoRoomsAndACorridor());
  const TrafficGraph& g = sc.graph;
  ASSERT_GT(g.num_nodes(), 30);
  for (int n = 0; n < g.num_nodes(); ++n) {
    const Eigen::Vector2i c = sc.costmap.geometry().WorldToCell(g.Position(n));
    EXPECT_TRUE(sc.costmap.IsTraversable(c.x(), c.y())) << "node " << n;
  }
  // The corridor (y = 1.5) runs along the edge between two rows of squares: both rows get
  // a node, so close together that they are one resource.
  for (double x = 4.25; x < 5.9; x += 0.5) {
    const int below = g.NodeAt({x, 1.45}), above = g.NodeAt({x, 1.55});
    ASSERT_GE(below, 0) << x;
    ASSERT_GE(above, 0) << x;
    EXPECT_NE(below, above);
    EXPECT_NEAR(g.Position(below).y(), 1.5, 0.2);
    EXPECT_TRUE(g.InConflict(below, above)) << "corridor nodes at x = " << x;
    EXPECT_FALSE(g.InConflict(below, g.NodeAt({x + 0.5, 1.45})));
  }
  EXPECT_EQ(g.NodeAt({5, 0.2}), -1) << "inside the wall, no node within a square";
}

// maps/corridor (the corridor test's world) as the fleet server sees it.
struct CorridorWorld {
  CorridorWorld() : costmap(Load()), graph(costmap, options) {}
  static grid::OccupancyGrid Load() {
    auto map = io::LoadRosMap(std::string(SONARFLEET_SOURCE_DIR) + "/maps/corridor.yaml");
    EXPECT_TRUE(map.ok()) << map.error();
    return map.ok() ? map->grid : testing_support::FreeGrid(10, 10);
  }
  planning::Costmap costmap;
  TrafficOptions options;
  TrafficGraph graph;
};

// Nodes keep node_clearance_m from the walls where their square has room for it: a robot
// waiting at the corridor test's node next to the west mouth, 0.22 m from the wall, could
// not turn out of it (its sonar avoidance stopped it) and its task failed.
TEST(TrafficGraph, NodesKeepClearOfTheWallsWhereTheSquareHasRoom) {
  const CorridorWorld world;
  const planning::Costmap& costmap = world.costmap;
  const TrafficOptions& options = world.options;
  const TrafficGraph& graph = world.graph;
  const int mouth = graph.NodeAt({3.8, 2.35});
  ASSERT_GE(mouth, 0);
  EXPECT_GE(costmap.Clearance(graph.Position(mouth)), options.node_clearance_m - 1e-9);
  int clear = 0;
  for (int n = 0; n < graph.num_nodes(); ++n) clear += costmap.Clearance(graph.Position(n)) >= options.node_clearance_m - 1e-9;
  EXPECT_GT(clear, graph.num_nodes() * 3 / 4) << "most nodes (squares cut by a wall have no room)";
}

TEST(TrafficPlanner, CrossingRobotsNeverMeet) {
  const Scene sc(RectRooms(8, 8, {{0.1, 0.1, 7.9, 7.9}}));
  const auto req = Pair({0.75, 3.75}, {7.25, 3.75}, {3.75, 0.75}, {3.75, 7.25});
  const TrafficPlan plan = PlanAndCheck(sc, req);
  EXPECT_EQ(plan.robots[0].nodes.size(), 14u) << "the older request goes straight: 13 cells";
  // The other one loses at most two steps (a wait or a side step) to let it pass.
  EXPECT_LE(plan.robots[1].nodes.size(), 14u + 2);
  ExpectRobustExecution(sc, plan, 1);
}

TEST(TrafficPlanner, HeadOnInACorridorOneRobotWide) {
  const Scene sc(testing_support::TwoRoomsAndACorridor());
  const TrafficGraph& g = sc.graph;
  const auto req = Pair({1.25, 1.5}, {8.75, 1.5}, {8.75, 1.25}, {1.25, 1.25});
  const TrafficPlan plan = PlanTraffic(g, req, 0, sc.options);
  EXPECT_EQ(plan.robots[0].outcome, PlanOutcome::kPlanned);
  EXPECT_EQ(plan.robots[1].outcome, PlanOutcome::kPlanned);
  ExpectConflictFree(plan);
  ExpectArrives(g, plan, 0, *req[0].goal);
  ExpectArrives(g, plan, 1, *req[1].goal);
  // b must wait in its room while a is in the corridor (4 nodes): it arrives later than
  // its own shortest path (16 steps) by at least the corridor's length.
  EXPECT_GE(plan.robots[1].nodes.size(), 16u + 4);
  for (int seed = 1; seed <= 5; ++seed) ExpectRobustExecution(sc, plan, seed);
}

// Three robots in each room of TwoRoomsAndACorridor() swap ends, the west ones first.
std::vector<TrafficRequest> SixSwapEnds() {
  std::vector<TrafficRequest> req;
  for (int i = 0; i < 3; ++i) {
    const double y = 0.75 + i * 0.75;
    req.push_back(Go("w" + std::to_string(i), {0.75, y}, Eigen::Vector2d(9.25, y), 0, i));
    req.push_back(Go("e" + std::to_string(i), {9.25, y}, Eigen::Vector2d(0.75, y), 0, 10 + i));
  }
  return req;
}

TEST(TrafficPlanner, SixRobotsSwapEndsThroughTheCorridor) {
  const Scene sc(testing_support::TwoRoomsAndACorridor());
  const TrafficGraph& g = sc.graph;
  const std::vector<TrafficRequest> req = SixSwapEnds();
  const TrafficPlan plan = PlanAndCheck(sc, req);
  for (size_t i = 0; i < req.size(); ++i) {
    EXPECT_EQ(plan.robots[i].outcome, PlanOutcome::kPlanned) << req[i].robot_id;
    ExpectArrives(g, plan, i, *req[i].goal);
  }
  for (int seed = 1; seed <= 5; ++seed) ExpectRobustExecution(sc, plan, seed);
}

// The jam of the corridor test (docs/traffic.md): robots stop at their hold points a little
// short of the waypoint, still within min_separation_m of the node they came from, and the
// clearance gate kept whoever waited for that node out for good; with waits the other way
// round (r1 waits for r4 to clear, r4 for r0 to pass, r0 for r1 to clear) nobody moved.
// A robot that stands within settled_m of its waypoint is at that node.
TEST(TrafficExecution, RobotsStoppingShortAtTheirHoldPointsDoNotJam) {
  const Scene sc(testing_support::TwoRoomsAndACorridor());
  const std::vector<TrafficRequest> req = SixSwapEnds();
  const TrafficPlan plan = PlanAndCheck(sc, req);
  // 0.5 m between nodes, stopping 0.1 m short: 0.4 m from the node before, inside its
  // 0.45 m clearance. (Contacts are not checked on 0.5 m cells: robots cutting corners
  // pass closer than two radii to a neighbouring node; the server uses 0.6 m, below.)
  const double hold_short_m = 0.1;
  ASSERT_LT(sc.options.cell_m - hold_short_m, sc.options.min_separation_m);
  ASSERT_LT(hold_short_m, sc.options.settled_m);
  TrafficOptions without = sc.options;
  without.settled_m = 0;
  int jams_without = 0;
  for (int seed = 1; seed <= 5; ++seed) {
    EXPECT_EQ(DriveRoutes(sc.graph, plan, sc.options, hold_short_m, seed, 0.0), "") << "seed " << seed;
    jams_without += DriveRoutes(sc.graph, plan, without, hold_short_m, seed, 0.0).rfind("deadlock", 0) == 0;
  }
  EXPECT_GT(jams_without, 0) << "the scenario must jam without the settled rule";
}

// The corridor test's six robots swapping ends (the robots' starts are the targets: r0 goes
// to r5's, ...), from where they were (localized, exploring done) when the last task was
// assigned in a run that jammed.
std::vector<TrafficRequest> CorridorRunRequests() {
  const std::vector<Eigen::Vector2d> starts = {{1.2, 0.9}, {1.2, 1.75}, {1.2, 2.6},
                                               {9.4, 3.0}, {9.4, 2.0},  {8.4, 0.6}};
  const std::vector<Eigen::Vector2d> at = {{1.46, 0.76}, {1.33, 1.72}, {1.40, 2.27},
                                           {9.32, 2.90}, {9.23, 1.98}, {8.35, 0.77}};
  std::vector<TrafficRequest> req;
  for (size_t i = 0; i < starts.size(); ++i)
    req.push_back(Go("r" + std::to_string(i), at[i], starts[5 - i], 0, static_cast<int64_t>(i)));
  return req;
}

// The corridor test's world and robots (maps/corridor, tests/fleet_corridor_test.sh): six
// robots swap ends, the older task first. Agents stopping within their hold tolerance
// (0.1 m) get everyone through with no contact; within the task's 0.25 m, as before, the
// fleet jams at the corridor's east end.
TEST(TrafficExecution, TheCorridorTestsSwapGetsEveryoneThroughWithoutContact) {
  const CorridorWorld world;
  const TrafficOptions& options = world.options;
  const TrafficGraph& graph = world.graph;
  const std::vector<TrafficRequest> req = CorridorRunRequests();
  const TrafficPlan plan = PlanTraffic(graph, req, 0, options);
  ExpectConflictFree(plan);
  for (size_t i = 0; i < req.size(); ++i) {
    ASSERT_EQ(plan.robots[i].outcome, PlanOutcome::kPlanned) << req[i].robot_id;
    ExpectArrives(graph, plan, i, *req[i].goal);
  }
  int jams_at_task_tolerance = 0;
  for (int seed = 1; seed <= 5; ++seed) {
    EXPECT_EQ(DriveRoutes(graph, plan, options, 0.1, seed), "") << "seed " << seed;
    jams_at_task_tolerance += DriveRoutes(graph, plan, options, 0.22, seed).rfind("deadlock", 0) == 0;
  }
  EXPECT_GT(jams_at_task_tolerance, 0) << "stopping 0.22 m short (the task's tolerance) must jam as in the run";
}

// The jam of the run (docs/traffic.md, cause 1) is a cycle of three robots waiting for
// each other at the corridor's east end; the server's deadlock detection finds it.
TEST(TrafficExecution, TheCorridorJamIsAThreeRobotWaitCycle) {
  const CorridorWorld world;
  const std::vector<TrafficRequest> req = CorridorRunRequests();
  const TrafficPlan plan = PlanTraffic(world.graph, req, 0, world.options);
  int jams = 0;
  for (int seed = 1; seed <= 5; ++seed) {
    const std::string why = DriveRoutes(world.graph, plan, world.options, 0.22, seed);
    if (why.rfind("deadlock", 0) != 0) continue;
    ++jams;
    // The run's: r1 waits for r4, r4 for r0, r0 for r1 (docs/traffic.md, cause 1).
    EXPECT_EQ(why.substr(why.find("cycle:") + 6), " r0 r1 r4") << why;
  }
  EXPECT_GT(jams, 0);
}

TEST(FindWaitCycle, FindsTwoAndThreeRobotCyclesAndNothingElse) {
  EXPECT_EQ(FindWaitCycle({}), std::vector<size_t>{});
  EXPECT_EQ(FindWaitCycle({-1, -1, -1}), std::vector<size_t>{});
  EXPECT_EQ(FindWaitCycle({1, 2, -1}), std::vector<size_t>{}) << "a chain ends";
  EXPECT_EQ(FindWaitCycle({1, 0}), (std::vector<size_t>{0, 1}));
  EXPECT_EQ(FindWaitCycle({-1, 3, -1, 1}), (std::vector<size_t>{1, 3}));
  EXPECT_EQ(FindWaitCycle({2, 0, 1}), (std::vector<size_t>{0, 2, 1})) << "in wait order";
  // A tail into a cycle: the tail is not part of it.
  EXPECT_EQ(FindWaitCycle({1, 2, 3, 4, 2}), (std::vector<size_t>{2, 3, 4}));
  EXPECT_EQ(FindWaitCycle({1, 2, 5, 2}), std::vector<size_t>{}) << "an index out of range ends a chain";
}

// Plans whose robots are not where the execution's progress has them give gate cycles:
// made by hand here (the planner never makes them: swaps are forbidden).
TEST(TrafficExecution, WaitCyclesOfTwoAndThreeRobotsOnHandMadePlans) {
  const Scene sc(RectRooms(4, 4, {{0.1, 0.1, 3.9, 3.9}}));
  const TrafficGraph& g = sc.graph;
  const int a = g.NodeAt({0.75, 0.75}), b = g.NodeAt({2.25, 0.75}), c = g.NodeAt({1.25, 2.75});
  ASSERT_GE(std::min({a, b, c}), 0);
  auto robot = [](const std::string& id, std::vector<int> nodes) {
    RobotPlan r;
    r.robot_id = id;
    r.outcome = PlanOutcome::kPlanned;
    r.nodes = std::move(nodes);
    return r;
  };
  auto waits = [](const TrafficExecution& ex) {
    std::vector<int> w;
    for (size_t i = 0; i < ex.num_robots(); ++i) w.push_back(ex.BlockedBy(i));
    return w;
  };
  TrafficPlan two;
  two.step_s = 2;
  two.robots = {robot("x", {a, b}), robot("y", {b, a})};  // each into the other's start
  const TrafficExecution ex2(g, two, sc.options);
  EXPECT_EQ(ex2.BlockedBy(0), 1);
  EXPECT_EQ(ex2.BlockedBy(1), 0);
  EXPECT_EQ(FindWaitCycle(waits(ex2)), (std::vector<size_t>{0, 1}));
  TrafficPlan three;
  three.step_s = 2;
  three.robots = {robot("x", {a, b}), robot("y", {b, c}), robot("z", {c, a})};  // a rotation
  const TrafficExecution ex3(g, three, sc.options);
  EXPECT_EQ(FindWaitCycle(waits(ex3)), (std::vector<size_t>{0, 1, 2}));
  // z waits at its node instead (its route goes elsewhere): no cycle, x and y wait in a chain.
  const int d = g.NodeAt({3.25, 3.25});
  three.robots[2] = robot("z", {c, c, d});
  const TrafficExecution chain(g, three, sc.options);
  EXPECT_EQ(FindWaitCycle(waits(chain)), std::vector<size_t>{});
  EXPECT_EQ(chain.BlockedBy(0), 1);
  EXPECT_EQ(chain.BlockedBy(1), 2);
  EXPECT_EQ(chain.BlockedBy(2), -1);
}

TEST(TrafficPlanner, TwoNeighboursSwapPlacesWithoutPassingThroughEachOther) {
  const Scene sc(RectRooms(4, 4, {{0.1, 0.1, 3.9, 3.9}}));
  const auto req = Pair({1.75, 1.75}, {2.25, 1.75}, {2.25, 1.75}, {1.75, 1.75});
  const TrafficPlan plan = PlanAndCheck(sc, req);
  EXPECT_GT(plan.robots[1].nodes.size(), 2u) << "b steps aside";
  ExpectRobustExecution(sc, plan, 3);
}

TEST(TrafficPlanner, AnIdleRobotParkedOnAnothersGoalMovesAside) {
  const Scene sc(testing_support::TwoRoomsAndACorridor());
  const TrafficGraph& g = sc.graph;
  const Eigen::Vector2d goal(8.75, 1.5);
  const std::vector<TrafficRequest> req = {Go("a", {1.25, 1.5}, goal), Go("parked", goal, std::nullopt)};
  const TrafficPlan plan = PlanTraffic(g, req, 0, sc.options);
  EXPECT_EQ(plan.robots[0].outcome, PlanOutcome::kPlanned);
  EXPECT_EQ(plan.robots[1].outcome, PlanOutcome::kYielding);
  ExpectConflictFree(plan);
  ExpectArrives(g, plan, 0, goal);
  EXPECT_NE(plan.robots[1].nodes.back(), g.NodeAt(goal));
  ExpectRobustExecution(sc, plan, 4);
}

TEST(TrafficPlanner, AnIdleRobotInTheCorridorClearsIt) {
  const Scene sc(testing_support::TwoRoomsAndACorridor());
  const TrafficGraph& g = sc.graph;
  const std::vector<TrafficRequest> req = {Go("a", {1.25, 1.5}, Eigen::Vector2d(8.75, 1.5)),
                                           Go("parked", {5.25, 1.5}, std::nullopt)};
  const TrafficPlan plan = PlanTraffic(g, req, 0, sc.options);
  EXPECT_EQ(plan.robots[1].outcome, PlanOutcome::kYielding);
  ExpectConflictFree(plan);
  ExpectArrives(g, plan, 0, *req[0].goal);
  ExpectRobustExecution(sc, plan, 5);
}

TEST(TrafficPlanner, AnUnreachableGoalHoldsAndOthersPlanAround) {
  // Two rooms without a connection.
  const Scene sc(RectRooms(10, 3, {{0.1, 0.1, 4, 2.9}, {6, 0.1, 9.9, 2.9}}));
  const TrafficGraph& g = sc.graph;
  const std::vector<TrafficRequest> req = {Go("stranded", {1.25, 1.25}, Eigen::Vector2d(8.75, 1.5), 5),
                                           Go("b", {0.75, 1.25}, Eigen::Vector2d(2.25, 1.25))};
  const TrafficPlan plan = PlanTraffic(g, req, 0, sc.options);
  EXPECT_EQ(plan.robots[0].outcome, PlanOutcome::kHolding);
  EXPECT_EQ(plan.robots[1].outcome, PlanOutcome::kPlanned);
  ExpectConflictFree(plan);
  ExpectArrives(g, plan, 1, *req[1].goal);
}

TEST(TrafficPlanner, ARobotHoldingInTheCorridorIsMovedAsideForAnother) {
  // The east room is cut in two: "stuck" in the corridor wants the cut-off part.
  const Scene sc(RectRooms(10, 3, {{0.1, 0.1, 4, 2.9}, {4, 1.15, 6, 1.85}, {6, 0.1, 8.4, 2.9}, {8.8, 0.1, 9.9, 2.9}}));
  const auto req = Pair({1.25, 1.5}, {7.75, 1.5}, {5.25, 1.5}, {9.4, 1.5});
  const TrafficPlan plan = PlanAndCheck(sc, req);
  EXPECT_EQ(plan.robots[0].outcome, PlanOutcome::kPlanned);
  EXPECT_EQ(plan.robots[1].outcome, PlanOutcome::kYielding);
  EXPECT_GT(sc.graph.Position(plan.robots[1].nodes.back()).x(), 6.0) << "out of the corridor";
  ExpectRobustExecution(sc, plan, 6);
}

// A route that steps aside and back (a -> b -> a, to let someone through a): back near a
// without having been at b is no progress. The "one further after a missed report" rule
// took it for a at the second visit, and the robot the step made room for met it head-on
// (the corridor test, docs/traffic.md).
TEST(TrafficExecution, AStepAsideAndBackIsNotSkipped) {
  const Scene sc(testing_support::TwoRoomsAndACorridor());
  const TrafficGraph& g = sc.graph;
  const int s = g.NodeAt({1.25, 1.25}), a = g.NodeAt({1.75, 1.25}), b = g.NodeAt({1.75, 0.75}),
            d = g.NodeAt({2.25, 1.25});
  ASSERT_GE(std::min({s, a, b, d}), 0);
  TrafficPlan plan;
  plan.step_s = sc.options.step_s;
  RobotPlan r;
  r.robot_id = "r";
  r.outcome = PlanOutcome::kPlanned;
  r.nodes = {s, a, b, a, d};
  plan.robots = {r};
  TrafficExecution ex(g, plan, sc.options);
  ASSERT_EQ(ex.route(0).size(), 4u);
  ex.Observe(0, g.Position(a));
  EXPECT_EQ(ex.progress(0), 1);
  ex.Observe(0, g.Position(a) + Eigen::Vector2d(0.05, 0.05));
  EXPECT_EQ(ex.progress(0), 1) << "still at a: the step aside to b is not done";
  ex.Observe(0, g.Position(b));
  EXPECT_EQ(ex.progress(0), 2);
  ex.Observe(0, g.Position(a));
  EXPECT_EQ(ex.progress(0), 3);
  // Then on to d.
  ex.Observe(0, g.Position(d));
  EXPECT_EQ(ex.progress(0), 4);
}

// A robot that drove on into a waypoint it may not enter yet (its permission withdrawn by a
// new plan while it drove) is not counted in it: the order there is broken, re-plan. The
// corridor test had r5 counted in a node r4 was let into next: they met and stood there.
TEST(TrafficExecution, EnteringAWaypointBeforeItsTurnAsksForAReplan) {
  const Scene sc(testing_support::TwoRoomsAndACorridor());
  const auto req = Pair({1.25, 1.5}, {8.75, 2.25}, {9.25, 0.6}, {1.25, 2.25});
  TrafficExecution ex(sc.graph, PlanTraffic(sc.graph, req, 0, sc.options), sc.options);
  const int b_allowed = ex.Allowed(1);
  ASSERT_LT(b_allowed, static_cast<int>(ex.route(1).size()));
  for (int k = 0; k < b_allowed; ++k) EXPECT_TRUE(ex.Observe(1, ex.route(1)[k].position));
  EXPECT_EQ(ex.progress(1), b_allowed);
  EXPECT_FALSE(ex.Observe(1, ex.route(1)[b_allowed].position)) << "in the corridor's mouth before a has passed";
  EXPECT_EQ(ex.progress(1), b_allowed) << "not counted as entered";
}

TEST(TrafficExecution, ProgressDeviationAndGates) {
  const Scene sc(testing_support::TwoRoomsAndACorridor());
  const TrafficGraph& g = sc.graph;
  const auto req = Pair({1.25, 1.5}, {8.75, 2.25}, {9.25, 0.6}, {1.25, 2.25});
  TrafficExecution ex(g, PlanTraffic(g, req, 1000, sc.options), sc.options);
  EXPECT_EQ(ex.route(0).front().utime, 1000 + static_cast<int64_t>(sc.options.step_s * 1e6));
  EXPECT_EQ(ex.Allowed(0), static_cast<int>(ex.route(0).size())) << "a goes first: nothing to wait for";
  // b may not enter the corridor before a has gone through it.
  const int b_allowed = ex.Allowed(1);
  ASSERT_LT(b_allowed, static_cast<int>(ex.route(1).size()));
  ASSERT_GT(b_allowed, 0);
  EXPECT_GT(ex.route(1)[b_allowed - 1].position.x(), 6.0) << "b waits in its room";
  EXPECT_LT(ex.route(1)[b_allowed].position.x(), 6.0) << "at the corridor's mouth";
  // b's turn at the corridor's mouth comes when a has left the node before it by enough:
  // a in the next node's square but still within min_separation_m of it is not enough.
  int shared = -1;  // a's waypoint at the node b may not enter
  for (size_t k = 0; k < ex.route(0).size(); ++k)
    if (g.InConflict(ex.route(0)[k].node, ex.route(1)[b_allowed].node)) shared = static_cast<int>(k);
  ASSERT_GE(shared, 0);
  ASSERT_LT(shared + 1, static_cast<int>(ex.route(0).size()));
  for (int k = 0; k <= shared; ++k) EXPECT_TRUE(ex.Observe(0, ex.route(0)[k].position));
  const Eigen::Vector2d from = ex.route(0)[shared].position, to = ex.route(0)[shared + 1].position;
  const Eigen::Vector2d near = from + 0.6 * (to - from);
  ASSERT_LT((near - ex.route(1)[b_allowed].position).norm(), sc.options.min_separation_m);
  EXPECT_TRUE(ex.Observe(0, near));
  EXPECT_EQ(ex.progress(0), shared + 2) << "entered the next waypoint";
  EXPECT_EQ(ex.Allowed(1), b_allowed) << "but is still too close to the node b waits for";
  EXPECT_TRUE(ex.Observe(0, to));
  EXPECT_GT(ex.Allowed(1), b_allowed);
  for (size_t k = shared + 2; k < ex.route(0).size(); ++k) EXPECT_TRUE(ex.Observe(0, ex.route(0)[k].position));
  EXPECT_EQ(ex.progress(0), static_cast<int>(ex.route(0).size()));
  EXPECT_EQ(ex.Allowed(1), static_cast<int>(ex.route(1).size())) << "a has arrived: the way is clear";
  EXPECT_FALSE(ex.Observe(1, {9.25, 2.6})) << "2 m off its route";
}

}  // namespace
}  // namespace sonarfleet::fleet
