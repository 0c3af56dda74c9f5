#pragma once
// Traffic between robots: prioritized planning with reservations in space and time
// (Silver, "Cooperative Pathfinding", AIIDE 2005: space-time A* against a reservation
// table, one robot after another in priority order), executed robustly with an action
// dependency graph (Hoenig et al., "Persistent and Robust Execution of MAPF Schedules in
// Warehouses", RA-L 2019): a robot may enter a cell only once every robot planned to visit
// that cell before it has left it, so a robot that is late never meets one that is on time.
//
// The search graph is coarse: one node per cell_m square of the inflated costmap that has a
// free fine cell (the free cell nearest the square's centre), 4-connected where free fine
// cells inside the two squares join them. One time step is step_s.
//
// Rules that keep the fleet out of deadlock:
// - idle robots are static obstacles, a robot at its goal stays there (reserved to the end);
// - priority: higher task priority first, then the older request;
// - a robot that finds no plan is moved to the front and everyone is planned again
//   (swapped priority), up to one round per robot;
// - an idle robot standing on the path a blocked robot needs (or on its goal) is sent to
//   the nearest node off that path ("yielding"), and so is a robot that holds (below);
// - whoever still finds no plan holds its node (a static obstacle for the others) and is
//   planned again at the next re-plan.
// Pure: positions, goals and time are arguments.
#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "core/planning/costmap.h"

namespace sonarfleet::fleet {

struct TrafficOptions {
  double cell_m = 0.6;        // side of a traffic cell (one robot per cell; 0.26 m between robots in neighbouring cells)
  double step_s = 2.0;        // time to cross one cell (nominal speed and turning)
  int horizon_steps = 300;    // space-time search horizon
  int start_hold_steps = 2;   // not-yet-planned robots keep their start node this long
  double deviation_m = 0.7;   // farther than this from its route: re-plan
  // Nodes closer than this (a robot's diameter and a margin) are one resource: a robot on
  // one of them reserves them all (two squares across a narrow corridor both get a node).
  double min_separation_m = 0.45;
  // A robot within this of the waypoint it entered last stands at that node: it has left the
  // one before, whatever the distance between the two nodes. Without it a robot that stopped
  // at its hold point short of min_separation_m from the node it came from blocked whoever
  // waited for that node for good, and with a wait the other way round the fleet jammed
  // (the corridor test, docs/traffic.md). Agents stop closer than this at a hold point
  // (navigation::NavigatorOptions::route_hold_tolerance_m).
  double settled_m = 0.15;
  // A node is the free cell nearest its square's centre with at least this clearance to
  // the map's obstacles (robot radius and room to turn), else the nearest free cell.
  double node_clearance_m = 0.3;
};

class TrafficGraph {
 public:
  TrafficGraph(const planning::Costmap& costmap, const TrafficOptions& options);

  int num_nodes() const { return static_cast<int>(position_.size()); }
  const Eigen::Vector2d& Position(int node) const { return position_[node]; }
  const std::vector<int>& Neighbours(int node) const { return neighbours_[node]; }
  // Nodes a robot on `node` keeps others out of (within min_separation_m, itself first).
  const std::vector<int>& Conflicts(int node) const { return conflicts_[node]; }
  bool InConflict(int a, int b) const;
  // The node of the square containing p, else the nearest node within one square around;
  // -1 when there is none (p far from every free cell).
  int NodeAt(const Eigen::Vector2d& p) const;
  // Hops from every node to `goal` avoiding `blocked` nodes (-1 = unreachable).
  std::vector<int> HopsTo(int goal, const std::vector<bool>& blocked) const;

 private:
  bool ConnectedWithin(const planning::Costmap& costmap, const Eigen::Vector2d& a, const Eigen::Vector2d& b, int sx0,
                       int sy0, int sx1, int sy1) const;

  TrafficOptions options_;
  Eigen::Vector2d origin_;
  int width_ = 0, height_ = 0;
  std::vector<int> node_of_square_;  // -1 = none
  std::vector<Eigen::Vector2d> position_;
  std::vector<std::vector<int>> neighbours_;
  std::vector<std::vector<int>> conflicts_;
};

struct TrafficRequest {
  std::string robot_id;
  Eigen::Vector2d position = Eigen::Vector2d::Zero();  // map frame, estimated
  std::optional<Eigen::Vector2d> goal;                  // none: idle (a static obstacle)
  int priority = 0;                                     // higher plans first
  int64_t since_utime = 0;                              // older (smaller) plans first among equals
};

enum class PlanOutcome { kPlanned, kIdle, kYielding, kHolding };
const char* PlanOutcomeName(PlanOutcome outcome);

struct RobotPlan {
  std::string robot_id;
  PlanOutcome outcome = PlanOutcome::kIdle;
  std::vector<int> nodes;  // node at steps 0, 1, ... (waits repeat a node); stays at the last
};

struct TrafficPlan {
  int64_t start_utime = 0;
  double step_s = 0;
  std::vector<RobotPlan> robots;  // the order of the requests
  int priority_rounds = 0;        // how many rounds it took (1 = no swap)
};

// Plans every robot from its current node. Conflict-free: no two robots share a node at a
// step, none swap nodes between two steps (tested in traffic_planner_test.cc).
TrafficPlan PlanTraffic(const TrafficGraph& graph, const std::vector<TrafficRequest>& requests, int64_t utime,
                        const TrafficOptions& options);

// One robot's route as the directive carries it: the nodes it enters in order (no
// repeats, the start node excluded), with the planned time of entry.
struct Waypoint {
  int node = -1;
  Eigen::Vector2d position = Eigen::Vector2d::Zero();
  int step = 0;  // planned step of entry
  int64_t utime = 0;
};
std::vector<Waypoint> RouteOf(const TrafficGraph& graph, const TrafficPlan& plan, size_t robot);

// Follows the execution of one TrafficPlan: each robot's progress along its route and
// which waypoints it may enter now (the action dependency graph above).
class TrafficExecution {
 public:
  TrafficExecution() = default;
  TrafficExecution(const TrafficGraph& graph, const TrafficPlan& plan, const TrafficOptions& options);

  // A new pose of robot `robot` (index in the plan): advances its progress. Returns false
  // when it is farther than deviation_m from the rest of its route, or in a waypoint it may
  // not enter yet (nearer to it than to where it is): re-plan.
  bool Observe(size_t robot, const Eigen::Vector2d& position);
  // Waypoints already entered (0 = still at the start node).
  int progress(size_t robot) const { return progress_[robot]; }
  // Number of waypoints robot `robot` may enter now: every other robot planned at one of
  // them earlier has left it (entered its next waypoint and is min_separation_m away from
  // it, so the two cannot touch there, or stands at that next node, within settled_m).
  // Waypoint i is allowed when i < Allowed(robot). Once every robot stands at a node the
  // answer depends on the nodes alone, and on them the plan's order has no cycle: no
  // deadlock (Hoenig et al. 2019).
  int Allowed(size_t robot) const { return Gate(robot, nullptr); }
  // The robot (index) whose earlier visit keeps `robot` out of its next waypoint, or -1
  // when that waypoint is allowed, the robot has arrived or has no route. Edges of the
  // wait-for graph (FindWaitCycle).
  int BlockedBy(size_t robot) const;
  const std::vector<Waypoint>& route(size_t robot) const { return routes_[robot]; }
  const Eigen::Vector2d& position(size_t robot) const { return position_[robot]; }
  size_t num_robots() const { return routes_.size(); }

 private:
  // Allowed(robot); *blocker (when given) = the robot that closes the first gate, or -1.
  int Gate(size_t robot, int* blocker) const;

  const TrafficGraph* graph_ = nullptr;
  TrafficOptions options_;
  std::vector<Waypoint> start_;               // step 0 of each robot
  std::vector<std::vector<Waypoint>> routes_;
  std::vector<int> progress_;
  std::vector<Eigen::Vector2d> position_;  // last observed, per robot
};

// A cycle of robots waiting for each other: waits_for[i] is the robot i waits for (-1:
// none; TrafficExecution::BlockedBy, or the robot in the way of one its avoidance holds
// back). Returns one cycle in wait order (i, waits_for[i], ...) starting at its smallest
// index, empty when there is none. Such a cycle never resolves by itself (each waits for
// the next to move first): the plan's order has none on the nodes, so one means robots
// are not where the plan's progress has them (stopped short, pushed, mislocalized), or
// hold each other back physically.
std::vector<size_t> FindWaitCycle(const std::vector<int>& waits_for);

}  // namespace sonarfleet::fleet
