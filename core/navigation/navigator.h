#pragma once
// A robot's navigation on sonar alone, as one state machine: explore (wander) until the
// localizer says localized, then plan with A* on the inflated costmap, follow the path,
// let the sonar avoidance slow, stop or go around what the map does not show, replan
// when blocked or off the path, and recover when stuck. Pure: sensor data, the
// localization estimate and time come in as arguments; a twist goes out.
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "core/control/path_follower.h"
#include "core/control/sonar_avoidance.h"
#include "core/control/stuck_detector.h"
#include "core/control/wander.h"
#include "core/localization/known_robots.h"
#include "core/localization/sonar_mcl.h"
#include "core/navigation/explore_target.h"
#include "core/planning/astar_planner.h"
#include "core/planning/costmap.h"
#include "core/planning/heuristic.h"
#include "core/planning/path_smoother.h"

namespace sonarfleet::navigation {

enum class NavState { kIdle, kLocalizing, kFollowing, kAvoiding, kStuck, kPaused, kArrived, kFailed };
const char* NavStateName(NavState state);

enum class NavFailure { kNone, kInvalidGoal, kGoalOutsideMap, kGoalInObstacle, kUnreachable, kStuck, kBlocked };
const char* NavFailureName(NavFailure failure);

struct Goal {
  std::string id;
  geometry::Pose2 pose;                    // map frame
  double xy_tolerance_m = 0.15;
  std::optional<double> yaw_tolerance_rad;  // none: any heading
};

struct NavigatorOptions {
  planning::CostmapOptions costmap;
  planning::AStarOptions astar;
  planning::PathSmootherOptions smoother;
  control::PathFollowerOptions follower;
  control::SonarAvoidanceOptions avoidance;
  control::StuckDetectorOptions stuck;
  control::WanderOptions explore;      // while not localized
  double min_replan_interval_s = 1.0;  // off-path or blocked: replan at most this often
  int max_blocked_replans = 6;         // then the goal fails (kBlocked)
  int max_stuck_recoveries = 4;        // then the goal fails (kStuck)
  // The sonar avoidance has overridden the path's command (stopped the robot, or turns it
  // on the spot: another robot in the way, a gap it will not enter) for this long while the
  // robot got less than held_back_progress_m from where that began: a stuck recovery (back
  // up, turn), counted with the stuck detector's, so a robot blocked for good fails kStuck
  // after about (max_stuck_recoveries + 1) x max_held_back_s and the fleet server re-plans
  // or re-dispatches. The stuck detector alone never fires on a zero command (it means
  // "standing on purpose"), nor on turning: a robot stood "avoiding" for 180 s in the
  // corridor test (docs/traffic.md).
  double max_held_back_s = 10.0;
  double held_back_progress_m = 0.25;
  double obstacle_inflation_m = 0.05;  // echoes marked in the map for a replan, this thick
  bool avoid_map_obstacles = false;    // go-arounds also keep clear of mapped obstacles nearby
  // Exploring to localize, the map's obstacles near a converging estimate count like
  // echoes (SonarAvoidance's known points): a converging estimate fits the last readings, so
  // the map there is mostly what surrounds the robot, even when it is the wrong desk row.
  // The ring's 8 cones leave blind wedges ahead of the body's edges, and a desk corner met
  // at a slant echoes in none of them: exploring robots drove into such corners. Points
  // inside the footprint are dropped (they cannot be real: the estimate is off).
  bool explore_map_obstacles = true;
  double explore_map_radius_m = 1.0;
  // When the estimate stops converging (an audit re-seeds the filter at a look-alike, the
  // particles spread), the last converging estimate's obstacles are kept, carried along by
  // the odometry, for this long: the robot is still where it was a second ago. Without it
  // the demo's r3 lost its estimate to a look-alike one desk row off and drove into the
  // desk-top corner beside it 1.8 s later (0: forget at once).
  double explore_map_memory_s = 5.0;
  // Exploring by plan (> 0): after exploring this long (s) without being localized, while
  // the estimate is converging, it plans a path on the map from the estimate to a far place
  // away from where it has been (FarExploreTarget), and follows it on its odometry at the
  // wandering's cruise speed, under the same avoidance, while the estimate converges, is
  // lost or jumps (the path is where it was planned relative to the robot). It drops the
  // plan when it arrives (within explore_goal_tolerance_m), is off the path, or after twice
  // the path's driving time plus explore_plan_slack_s, and may plan again at once; when
  // blocked, or held back explore_plan_held_back_s without getting held_back_progress_m
  // on, it wanders and plans again explore_plan_spacing_s later at the earliest. A new map
  // drops the plan. A robot wandering in one of the office's look-alike rooms did
  // so for 40 m: what tells them apart is outside (docs/exploring.md). 0: wander only.
  double explore_plan_after_s = 10.0;
  ExploreTargetOptions explore_target;
  // Its paths are planned on a costmap whose clearance cost reaches farther and weighs more
  // (these widen costmap.inflation_radius_m / cost_scale / cost_decay_per_m, never
  // narrow them, so the map's landmark table stays admissible there): they keep to
  // the middle of the free space, because a wrong estimate shifts the whole path, and a
  // desk top's corner met at a slant echoes in none of the cones.
  double explore_inflation_radius_m = 1.0;
  double explore_cost_scale = 10.0;
  double explore_cost_decay_per_m = 5.0;
  double explore_plan_spacing_s = 3.0;
  double explore_plan_held_back_s = 5.0;
  double explore_plan_slack_s = 10.0;
  double explore_goal_tolerance_m = 0.3;
  double explore_visited_spacing_m = 0.5;
  // At the end of an allowed route (a hold point) it stops this close to the waypoint (or
  // within the goal's tolerance when that is tighter): the fleet server lets the robot
  // behind it into the node it came from only once it stands at the new one
  // (fleet::TrafficOptions::settled_m); with the goal's 0.25 m it stopped 0.2 m short, still
  // in the way, and the fleet jammed (docs/traffic.md).
  double route_hold_tolerance_m = 0.1;
};

// The costmap exploring plans on: the map's, with the explore_* clearance widening it.
planning::CostmapOptions ExploreCostmapOptions(const NavigatorOptions& options);

struct NavOutput {
  kinematics::Twist twist;
  NavState state = NavState::kIdle;
  NavFailure failure = NavFailure::kNone;
  std::string detail;                // why, for failures
  bool path_changed = false;         // a new path was planned this step
  double distance_remaining_m = 0.0;
};

// How long the sonar avoidance has held the robot back (changed the command it was given)
// without it getting `progress_m` on from where that began (odometry frame).
class HeldBackWatch {
 public:
  // One control step: `held` when the avoidance changed the command.
  void Update(int64_t utime, bool held, const Eigen::Vector2d& position, double progress_m) {
    if (!held) {
      since_utime_ = -1;
    } else if (since_utime_ < 0 || (position - from_).norm() >= progress_m) {
      since_utime_ = utime;
      from_ = position;
    }
  }
  bool HeldFor(int64_t utime, double seconds) const {
    return since_utime_ >= 0 && (utime - since_utime_) * 1e-6 >= seconds;
  }
  void Reset() { since_utime_ = -1; }

 private:
  int64_t since_utime_ = -1;  // -1: not held back
  Eigen::Vector2d from_ = Eigen::Vector2d::Zero();
};

class Navigator {
 public:
  Navigator(const grid::OccupancyGrid& map, const robot::RobotModel& model, const NavigatorOptions& options,
            uint64_t seed);

  // A new map (e.g. a new version from the server): rebuilds the costmap; the goal stays.
  void SetMap(const grid::OccupancyGrid& map);
  // Validates and takes a goal; on an invalid goal returns the failure (and keeps none).
  NavFailure SetGoal(const Goal& goal, std::string* detail = nullptr);
  void CancelGoal();
  void SetPaused(bool paused) { paused_ = paused; }
  // Traffic (a reserved route from the fleet server): drive through `via` (map frame, in
  // order) on the way to the goal, planning each leg on the costmap. With hold_at_end the
  // robot stops at via.back() (where it is, when via is empty) and waits there, reporting
  // kFollowing, until the next SetRoute. A new goal or CancelGoal clears the route.
  void SetRoute(const std::vector<Eigen::Vector2d>& via, bool hold_at_end);
  void ClearRoute();
  bool has_route() const { return route_set_; }
  const std::vector<Eigen::Vector2d>& route() const { return via_; }
  bool hold_at_end() const { return hold_at_end_; }
  // True while the robot waits at the end of its allowed route.
  bool holding() const { return holding_; }

  // Other robots where they say they are (map frame; e.g. the fleet's localized robots):
  // the avoidance keeps clear of their footprints while following a path, as of echoes
  // (control::RobotOutlineNear). Until the next call.
  void SetKnownRobots(std::vector<localization::KnownRobot> robots) { known_robots_ = std::move(robots); }

  // The clock changed source (the agent ticked on the wall clock until a simulator's
  // SIM_CLOCK came, far smaller): every timer (exploring's back-up, the stuck watch, a
  // recovery, the avoidance's readings and go-around, replan spacing) starts afresh; the
  // goal and the route stay. Without it an agent started before the simulator backed up
  // for seconds on a back-up that was to end at a wall-clock time.
  void RestartClock();

  void OnSonar(const sensors::SonarScan& scan);
  void OnOdometry(const sensors::OdometryMeasurement& odometry);
  // One control step at utime (us), dt_s after the previous one.
  NavOutput Step(int64_t utime, const localization::MclEstimate& estimate, const kinematics::Twist& current,
                 double dt_s);

  const std::optional<Goal>& goal() const { return goal_; }
  const std::vector<geometry::Pose2>& path() const { return path_; }
  NavState state() const { return state_; }

 private:
  bool Replan(const geometry::Pose2& from, int64_t utime, bool with_obstacles, NavOutput* out);
  // The follower for the goal, with the hold tolerance at a hold point.
  void ResetFollower();
  // A* through the route's points (or straight to the goal) on `costmap`.
  planning::PlanResult PlanLegs(planning::AStarPlanner& planner, const Eigen::Vector2d& from) const;
  void Fail(NavFailure failure, const std::string& detail, NavOutput* out);
  // Not localized: wander, or follow a plan to a far place (explore_plan_after_s).
  NavOutput Explore(int64_t utime, const localization::MclEstimate& est, const kinematics::Twist& current, double dt_s);
  bool PlanExplore(const localization::MclEstimate& est, int64_t utime);
  void DropExplorePlan();

  robot::RobotModel model_;
  NavigatorOptions options_;
  grid::OccupancyGrid map_;
  std::unique_ptr<planning::Costmap> costmap_;
  std::unique_ptr<planning::LandmarkHeuristic> landmarks_;
  std::unique_ptr<planning::AStarPlanner> planner_;
  std::unique_ptr<planning::Costmap> explore_costmap_;  // explore_inflation_radius_m
  std::unique_ptr<planning::AStarPlanner> explore_planner_;
  control::PathFollower follower_;
  control::SonarAvoidance avoidance_;
  control::StuckDetector stuck_;
  control::Wander explore_;
  geometry::Pose2 odom_pose_;
  // The last converging estimate's map obstacles, in the odometry frame, and when (explore_map_memory_s).
  std::vector<Eigen::Vector2d> explore_points_odom_;
  int64_t explore_points_utime_ = -1;
  // Exploring by plan: its follower (odometry frame), the time spent exploring since the
  // last localized step, where it has been (odometry frame), timers.
  control::PathFollower explore_follower_;
  double explore_time_s_ = 0.0;
  std::vector<Eigen::Vector2d> explore_visited_odom_;
  int64_t last_explore_plan_utime_ = -1;
  int64_t explore_plan_deadline_utime_ = -1;
  HeldBackWatch explore_held_back_;
  std::optional<Goal> goal_;
  std::vector<geometry::Pose2> path_;
  std::vector<Eigen::Vector2d> via_;
  std::vector<localization::KnownRobot> known_robots_;
  bool route_set_ = false, hold_at_end_ = false, holding_ = false;
  bool paused_ = false;
  NavState state_ = NavState::kIdle;
  int64_t last_replan_utime_ = -1;
  int blocked_replans_ = 0;
  int stuck_recoveries_ = 0;
  int64_t recovery_start_utime_ = -1;
  HeldBackWatch held_back_;  // following a path (max_held_back_s)
  bool last_recovery_held_back_ = false;
  control::RecoveryHint recovery_;
};

}  // namespace sonarfleet::navigation
