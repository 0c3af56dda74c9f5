#pragma once
// The fleet server's traffic glue: keeps one fleet::TrafficPlan for all robots, re-plans
// it when a goal changes (task assigned, done, requeued), a robot leaves its route, an idle
// robot moves, or someone holds (found no plan), and writes each robot's part into its
// directive: the waypoints it has yet to enter and, for each, the time from which it may
// enter it (the plan's time, or kBlockedUtime while another robot planned there before it
// has not left: core/fleet/traffic_planner.h).
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <sonarfleet/robot_directive_t.hpp>

#include "core/common/counters.h"
#include "core/fleet/traffic_planner.h"
#include "core/planning/costmap.h"

namespace sonarfleet::server {

struct TrafficServiceOptions {
  bool enabled = true;  // false: num_waypoints = 0, robots plan alone (as before traffic)
  fleet::TrafficOptions traffic;
  double min_replan_interval_s = 2.0;  // deviations re-plan at most this often
  double holding_replan_s = 5.0;       // someone found no plan: try again this often
  // A free waypoint's reservation time is its planned time less this: a robot ahead of the
  // plan by more waits, one behind it (or less ahead) drives on. The order between robots
  // does not depend on it (that is the blocked waypoints').
  double plan_time_slack_s = 4.0;
  // A wait cycle (fleet::FindWaitCycle: robots waiting at gates for each other, or one its
  // avoidance holds back waiting for the robot in its way) whose robots have entered no
  // waypoint for this long is a deadlock: counted (`deadlocks`) and broken at once by a
  // re-plan from where the robots stand, the cycle's youngest task planned last (around
  // the others as they are now). Longer than the agent's own recovery from being held
  // back (navigation::NavigatorOptions::max_held_back_s), which gets its chance first.
  double deadlock_s = 15.0;
  double demoted_s = 60.0;  // the robot planned last stays last this long, unless its goal changes
};

// The reservation time of a waypoint a robot may not enter yet (until a later directive).
inline constexpr int64_t kBlockedUtime = INT64_MAX;

// A robot as the planner sees it (position as reported, its task's target as goal; no
// goal: idle), and the task it was planned for.
struct TrafficRobot : fleet::TrafficRequest {
  std::string task_id;
  bool held_back = false;  // its navigation reports avoiding or stuck: maybe a robot in its way
};

class TrafficService {
 public:
  TrafficService(const planning::Costmap& costmap, const TrafficServiceOptions& options);

  // Every robot the server knows, at utime: follows progress, re-plans when needed.
  void Update(int64_t utime, const std::vector<TrafficRobot>& robots);
  // Fills num_waypoints, waypoints and reservation_utime of robot `id`'s directive (nothing
  // when traffic is off or the robot is not in the plan).
  void Fill(const std::string& id, robot_directive_t* directive) const;
  // True while robot `id` waits for traffic: its next waypoint is not free yet, or it
  // found no plan (the no-progress rule must not count that time against it).
  bool Waiting(const std::string& id) const;
  // The plan outcome for a robot (kIdle when unknown).
  fleet::PlanOutcome OutcomeOf(const std::string& id) const;
  const Counters& counters() const { return counters_; }
  // The last deadlock broken, e.g. "r0 -> r1 -> r4 -> r0 for 15.0 s; r4 planned last"
  // ("" when none yet).
  const std::string& last_deadlock() const { return last_deadlock_; }
  const fleet::TrafficGraph& graph() const { return graph_; }

 private:
  bool NeedsReplan(int64_t utime, const std::vector<TrafficRobot>& robots);
  void Replan(int64_t utime, const std::vector<TrafficRobot>& robots);
  // Follows wait cycles; on a deadlock re-plans (true).
  bool BreakDeadlock(int64_t utime, const std::vector<TrafficRobot>& robots);

  TrafficServiceOptions options_;
  fleet::TrafficGraph graph_;
  fleet::TrafficPlan plan_;
  fleet::TrafficExecution execution_;
  std::map<std::string, size_t> index_;           // robot id -> index in plan_
  std::map<std::string, std::string> planned_for_;  // robot id -> "task@x,y" it was planned with
  int64_t last_replan_utime_ = -1;
  bool deviated_ = false;
  Counters counters_;
  // The wait cycle being watched (robot ids in wait order), since when, and where its
  // robots were then; robots planned last after a deadlock (until, and the goal key then).
  std::vector<std::string> cycle_;
  std::vector<Eigen::Vector2d> cycle_from_;
  int64_t cycle_since_utime_ = 0;
  std::map<std::string, std::pair<int64_t, std::string>> demoted_;
  std::string last_deadlock_;
};

}  // namespace sonarfleet::server
