#include "core/navigation/navigator.h"

#include <algorithm>
#include <cmath>

namespace sonarfleet::navigation {

namespace {
constexpr double kMapObstacleRadiusM = 1.5;  // map obstacles the avoidance keeps clear of
constexpr size_t kMaxVisited = 400;         // exploring: visited points kept (every explore_visited_spacing_m)
// Exploring by plan: the path follower at the wandering's cruise speed.
control::PathFollowerOptions ExploreFollowerOptions(const NavigatorOptions& o) {
  control::PathFollowerOptions f = o.follower;
  f.desired_v_mps = std::min(f.desired_v_mps, o.explore.cruise_v_mps);
  f.yaw_goal_tolerance_rad.reset();
  f.xy_goal_tolerance_m = o.explore_goal_tolerance_m;
  return f;
}
}  // namespace

planning::CostmapOptions ExploreCostmapOptions(const NavigatorOptions& o) {
  planning::CostmapOptions wide = o.costmap;
  wide.inflation_radius_m = std::max(wide.inflation_radius_m, o.explore_inflation_radius_m);
  wide.cost_scale = std::max(wide.cost_scale, o.explore_cost_scale);
  wide.cost_decay_per_m = std::min(wide.cost_decay_per_m, o.explore_cost_decay_per_m);
  return wide;
}

const char* NavStateName(NavState s) {
  switch (s) {
    case NavState::kIdle: return "idle";
    case NavState::kLocalizing: return "localizing";
    case NavState::kFollowing: return "following";
    case NavState::kAvoiding: return "avoiding";
    case NavState::kStuck: return "stuck";
    case NavState::kPaused: return "paused";
    case NavState::kArrived: return "arrived";
    case NavState::kFailed: return "failed";
  }
  return "?";
}

const char* NavFailureName(NavFailure f) {
  switch (f) {
    case NavFailure::kNone: return "none";
    case NavFailure::kInvalidGoal: return "invalid goal";
    case NavFailure::kGoalOutsideMap: return "goal outside the map";
    case NavFailure::kGoalInObstacle: return "goal in an obstacle";
    case NavFailure::kUnreachable: return "goal unreachable";
    case NavFailure::kStuck: return "stuck";
    case NavFailure::kBlocked: return "blocked";
  }
  return "?";
}

Navigator::Navigator(const grid::OccupancyGrid& map, const robot::RobotModel& model, const NavigatorOptions& options,
                     uint64_t seed)
    : model_(model),
      options_(options),
      follower_(options.follower, model.limits),
      avoidance_(options.avoidance, model),
      stuck_(options.stuck),
      explore_(options.explore, model.sonar.mounts, seed),
      explore_follower_(ExploreFollowerOptions(options), model.limits) {
  options_.costmap.robot_radius_m = model.radius_m;
  SetMap(map);
}

void Navigator::RestartClock() {
  explore_.RestartClock();
  explore_follower_.Clear();
  last_explore_plan_utime_ = -1;
  explore_points_utime_ = -1;  // its age would count across the change of clock
  avoidance_.Reset();
  stuck_.Reset();
  recovery_start_utime_ = -1;
  last_replan_utime_ = -1;
  held_back_.Reset();
}

void Navigator::SetMap(const grid::OccupancyGrid& map) {
  map_ = map;
  costmap_ = std::make_unique<planning::Costmap>(map_, options_.costmap);
  landmarks_ = std::make_unique<planning::LandmarkHeuristic>(*costmap_);
  planner_ = std::make_unique<planning::AStarPlanner>(*costmap_, landmarks_.get(), options_.astar);
  explore_costmap_ = std::make_unique<planning::Costmap>(map_, ExploreCostmapOptions(options_));
  // Costs nowhere lower than the map's costmap: its landmark table stays admissible.
  explore_planner_ = std::make_unique<planning::AStarPlanner>(*explore_costmap_, landmarks_.get(), options_.astar);
  path_.clear();  // replanned on the next step
  follower_.Clear();
  explore_follower_.Clear();  // planned on the old map
}

NavFailure Navigator::SetGoal(const Goal& goal, std::string* detail) {
  auto reject = [&](NavFailure f, const std::string& why) {
    if (detail) *detail = why;
    return f;
  };
  if (!goal.pose.IsFinite() || !std::isfinite(goal.xy_tolerance_m) || goal.xy_tolerance_m <= 0)
    return reject(NavFailure::kInvalidGoal, "goal pose or tolerance not finite/positive");
  const Eigen::Vector2i c = map_.geometry().WorldToCell(goal.pose.translation());
  if (!map_.geometry().Contains(c)) return reject(NavFailure::kGoalOutsideMap, "goal is outside the map");
  if (costmap_->Class(c.x(), c.y()) != planning::CellClass::kFree)
    return reject(NavFailure::kGoalInObstacle, "goal is in or too close to an obstacle");
  goal_ = goal;
  path_.clear();
  blocked_replans_ = stuck_recoveries_ = 0;
  recovery_start_utime_ = -1;
  held_back_.Reset();
  ClearRoute();
  ResetFollower();
  return NavFailure::kNone;
}

void Navigator::ResetFollower() {
  control::PathFollowerOptions fo = options_.follower;
  if (goal_) {
    fo.xy_goal_tolerance_m = goal_->xy_tolerance_m;
    fo.yaw_goal_tolerance_rad = goal_->yaw_tolerance_rad;
  }
  if (route_set_ && hold_at_end_) fo.xy_goal_tolerance_m = std::min(fo.xy_goal_tolerance_m, options_.route_hold_tolerance_m);
  follower_ = control::PathFollower(fo, model_.limits);
}

void Navigator::SetRoute(const std::vector<Eigen::Vector2d>& via, bool hold_at_end) {
  via_ = via;
  route_set_ = true;
  hold_at_end_ = hold_at_end;
  holding_ = false;
  path_.clear();  // planned through the route on the next step
  ResetFollower();
}

void Navigator::ClearRoute() {
  const bool had = route_set_;
  if (route_set_) path_.clear();
  via_.clear();
  route_set_ = hold_at_end_ = holding_ = false;
  if (had) ResetFollower();
}

void Navigator::CancelGoal() {
  ClearRoute();
  goal_.reset();
  path_.clear();
  follower_.Clear();
  state_ = NavState::kIdle;
}

void Navigator::OnSonar(const sensors::SonarScan& scan) {
  avoidance_.OnSonar(scan);
  explore_.OnSonar(scan);
}

void Navigator::OnOdometry(const sensors::OdometryMeasurement& odometry) {
  odom_pose_ = odometry.pose;
  explore_.OnOdometry(odometry);
}

void Navigator::Fail(NavFailure failure, const std::string& detail, NavOutput* out) {
  out->failure = failure;
  out->detail = detail;
  out->state = state_ = NavState::kFailed;
  goal_.reset();
  path_.clear();
  follower_.Clear();
}

bool Navigator::Replan(const geometry::Pose2& from, int64_t utime, bool with_obstacles, NavOutput* out) {
  last_replan_utime_ = utime;
  planning::PlanResult plan;
  std::unique_ptr<planning::Costmap> temporary;
  if (with_obstacles) {
    // What blocks the path is not in the map: mark the echoes and plan around them. Marking
    // only raises costs, so the map's landmark table stays an admissible lower bound.
    grid::OccupancyGrid marked = map_;
    const auto& g = marked.geometry();
    const int r = static_cast<int>(std::ceil(options_.obstacle_inflation_m / g.resolution_m));
    for (const auto& p : avoidance_.ObstaclePointsInMap(from, utime)) {
      const Eigen::Vector2i c = g.WorldToCell(p);
      for (int dx = -r; dx <= r; ++dx)
        for (int dy = -r; dy <= r; ++dy)
          if (g.Contains(c.x() + dx, c.y() + dy)) marked.SetProbability(c.x() + dx, c.y() + dy, 0.99);
    }
    temporary = std::make_unique<planning::Costmap>(marked, options_.costmap);
    const bool reuse = landmarks_->CompatibleWith(*temporary);
    planning::AStarOptions ao = options_.astar;
    if (!reuse) ao.heuristic = planning::HeuristicKind::kOctile;
    planning::AStarPlanner planner(*temporary, reuse ? landmarks_.get() : nullptr, ao);
    plan = PlanLegs(planner, from.translation());
  } else {
    plan = PlanLegs(*planner_, from.translation());
  }
  if (!plan.ok()) {
    if (with_obstacles) return false;  // keep the old path; the caller counts blocked replans
    const planning::PlanError e = *plan.error;
    const NavFailure f = e == planning::PlanError::kGoalOutsideMap   ? NavFailure::kGoalOutsideMap
                         : e == planning::PlanError::kGoalInObstacle ? NavFailure::kGoalInObstacle
                         : e == planning::PlanError::kInvalidInput   ? NavFailure::kInvalidGoal
                                                                     : NavFailure::kUnreachable;
    Fail(f, plan.reason, out);
    return false;
  }
  const planning::SmoothedPath smoothed =
      planning::SmoothPath(temporary ? *temporary : *costmap_, plan.path.points_m, options_.smoother);
  path_ = smoothed.poses;
  if (!path_.empty() && goal_->yaw_tolerance_rad && !hold_at_end_) path_.back().theta = goal_->pose.theta;
  follower_.SetPath(path_);
  out->path_changed = true;
  return true;
}

planning::PlanResult Navigator::PlanLegs(planning::AStarPlanner& planner, const Eigen::Vector2d& from) const {
  std::vector<Eigen::Vector2d> targets = via_;
  if (!hold_at_end_ || targets.empty()) targets.push_back(hold_at_end_ ? from : goal_->pose.translation());
  planning::PlanResult all;
  Eigen::Vector2d a = from;
  for (const Eigen::Vector2d& b : targets) {
    planning::PlanResult leg = planner.Plan(a, b);
    if (!leg.ok()) return leg;
    const size_t skip = all.path.points_m.empty() ? 0 : 1;  // the leg starts where the last ended
    all.path.points_m.insert(all.path.points_m.end(), leg.path.points_m.begin() + std::min(skip, leg.path.points_m.size()),
                             leg.path.points_m.end());
    all.path.cost_m += leg.path.cost_m;
    a = b;
  }
  return all;
}

bool Navigator::PlanExplore(const localization::MclEstimate& est, int64_t utime) {
  last_explore_plan_utime_ = utime;
  const geometry::Pose2 map_from_odom = est.pose * odom_pose_.Inverse();
  std::vector<Eigen::Vector2d> visited;
  visited.reserve(explore_visited_odom_.size());
  for (const Eigen::Vector2d& v : explore_visited_odom_) visited.push_back(map_from_odom * v);
  const std::optional<Eigen::Vector2d> target =
      FarExploreTarget(*explore_costmap_, est.pose.translation(), visited, options_.explore_target);
  if (!target) return false;
  const planning::PlanResult plan = explore_planner_->Plan(est.pose.translation(), *target);
  if (!plan.ok()) return false;
  const planning::SmoothedPath smoothed =
      planning::SmoothPath(*explore_costmap_, plan.path.points_m, options_.smoother);
  // Followed on the odometry: the estimate may jump (an audit, a look-alike), the path
  // stays where it was planned relative to the robot.
  const geometry::Pose2 odom_from_map = map_from_odom.Inverse();
  std::vector<geometry::Pose2> path_odom;
  path_odom.reserve(smoothed.poses.size());
  for (const geometry::Pose2& p : smoothed.poses) path_odom.push_back(odom_from_map * p);
  if (!explore_follower_.SetPath(path_odom)) return false;
  const double speed = std::max(0.05, ExploreFollowerOptions(options_).desired_v_mps);
  const double allowed_s = std::clamp(options_.explore_plan_slack_s + 2.0 * explore_follower_.path_length_m() / speed, 0.0, 1e6);
  explore_plan_deadline_utime_ = utime + static_cast<int64_t>(1e6 * allowed_s);
  explore_held_back_.Reset();
  return true;
}

void Navigator::DropExplorePlan() {
  explore_follower_.Clear();
  explore_.RestartClock();  // its timers ran on while the plan drove
}

NavOutput Navigator::Explore(int64_t utime, const localization::MclEstimate& est, const kinematics::Twist& current,
                             double dt_s) {
  NavOutput out;
  explore_time_s_ += dt_s;
  if (explore_visited_odom_.empty() ||
      (explore_visited_odom_.back() - odom_pose_.translation()).norm() >= options_.explore_visited_spacing_m) {
    explore_visited_odom_.push_back(odom_pose_.translation());
    if (explore_visited_odom_.size() > kMaxVisited) explore_visited_odom_.erase(explore_visited_odom_.begin());
  }
  // Explore to localize: sonar-reactive wandering (it backs up on its own when stuck), or
  // after explore_plan_after_s a path to a far place, under the same swept-path stop law
  // as path following: the wandering's own thresholds alone let it graze walls its cones
  // do not see head-on.
  control::AvoidanceRequest request;
  request.current = current;
  request.pose = odom_pose_;
  request.remember_echoes = true;
  const bool converging = options_.explore_map_obstacles && est.state == localization::MclState::kConverging;
  const bool remembered = !converging && explore_points_utime_ >= 0 &&
                          (utime - explore_points_utime_) * 1e-6 < options_.explore_map_memory_s;
  if (!explore_follower_.has_path() && options_.explore_plan_after_s > 0.0 &&
      explore_time_s_ >= options_.explore_plan_after_s && est.state == localization::MclState::kConverging &&
      (last_explore_plan_utime_ < 0 || (utime - last_explore_plan_utime_) * 1e-6 >= options_.explore_plan_spacing_s))
    PlanExplore(est, utime);
  bool planned = false;
  if (explore_follower_.has_path()) {
    const control::FollowResult fr = explore_follower_.Compute(odom_pose_, current, dt_s);
    if (fr.status == control::FollowStatus::kFollowing && utime < explore_plan_deadline_utime_) {
      planned = true;
      request.desired = fr.twist;
      const geometry::Pose2 to_base = odom_pose_.Inverse();
      request.carrot_base = to_base * fr.lookahead_map;
      request.goal_base = to_base * fr.progress_point_map;
    } else {
      DropExplorePlan();
    }
  }
  if (!planned) {
    // With the map's obstacles in the stop law the wandering may pass closer to what its
    // diagonal cones hear (WanderOptions::front_half_angle_deg).
    const kinematics::Twist wish = explore_.Command(utime, converging || remembered);
    request.desired = wish;
    request.carrot_base = request.goal_base = {wish.v_mps >= 0.0 ? 1.0 : -1.0, 0.0};
  }
  if (converging) {
    explore_points_odom_.clear();
    for (const Eigen::Vector2d& p : control::MapObstaclesNear(map_, est.pose, options_.explore_map_radius_m))
      if (p.norm() > model_.radius_m) {
        request.known_points_base.push_back(p);
        explore_points_odom_.push_back(odom_pose_ * p);
      }
    explore_points_utime_ = utime;
  } else if (remembered) {
    const geometry::Pose2 base_from_odom = odom_pose_.Inverse();
    for (const Eigen::Vector2d& q : explore_points_odom_) {
      const Eigen::Vector2d p = base_from_odom * q;
      if (p.norm() > model_.radius_m) request.known_points_base.push_back(p);
    }
  }
  const control::AvoidanceResult ar = avoidance_.Filter(utime, request, dt_s);
  out.twist = ar.twist;
  if (planned) {
    // Blocked, or held back too long by what the map (at a maybe wrong estimate) did not
    // show: the wandering takes over, and a new plan may come after explore_plan_spacing_s.
    // Held back counts from where the avoidance began to change the command, as for goals.
    explore_held_back_.Update(utime, ar.state != control::AvoidanceState::kClear, odom_pose_.translation(),
                              options_.held_back_progress_m);
    if (ar.blocked || explore_held_back_.HeldFor(utime, options_.explore_plan_held_back_s)) {
      DropExplorePlan();
      last_explore_plan_utime_ = utime;
    }
  }
  out.state = state_ = NavState::kLocalizing;
  path_.clear();  // plan again from the pose found
  follower_.Clear();
  return out;
}

NavOutput Navigator::Step(int64_t utime, const localization::MclEstimate& est, const kinematics::Twist& current,
                          double dt_s) {
  NavOutput out;
  // Only the path-following branch below times being held back; every other one restarts it.
  HeldBackWatch held_back = held_back_;
  held_back_.Reset();
  if (paused_) {
    out.twist = kinematics::LimitTwist(model_.limits, current, {}, dt_s);
    out.state = state_ = NavState::kPaused;
    return out;
  }
  const bool localized = est.state == localization::MclState::kLocalized;
  if (!localized) return Explore(utime, est, current, dt_s);
  explore_time_s_ = 0.0;
  explore_visited_odom_.clear();
  explore_follower_.Clear();
  if (!goal_) {
    out.twist = kinematics::LimitTwist(model_.limits, current, {}, dt_s);
    out.state = state_ = (state_ == NavState::kArrived || state_ == NavState::kFailed) ? state_ : NavState::kIdle;
    return out;
  }
  // Recovering from being stuck: back up and turn, guarded by the sonars.
  if (recovery_start_utime_ >= 0) {
    const double elapsed = (utime - recovery_start_utime_) * 1e-6;
    if (elapsed < recovery_.duration_s()) {
      control::AvoidanceRequest request;
      request.desired = recovery_.CommandAt(elapsed);
      request.current = current;
      request.pose = odom_pose_;
      request.remember_echoes = true;
      const auto r = avoidance_.Filter(utime, request, dt_s);
      out.twist = r.twist;
      out.state = state_ = NavState::kStuck;
      stuck_.Update(utime, out.twist, odom_pose_);
      return out;
    }
    recovery_start_utime_ = -1;
    stuck_.Reset();
    path_.clear();
  }
  holding_ = false;
  if (route_set_ && hold_at_end_ && via_.empty()) {
    // Not allowed into the first waypoint yet: wait where it is.
    out.twist = kinematics::LimitTwist(model_.limits, current, {}, dt_s);
    out.state = state_ = NavState::kFollowing;
    holding_ = true;
    return out;
  }
  if (path_.empty() && !Replan(est.pose, utime, false, &out)) return out;

  control::FollowResult fr = follower_.Compute(est.pose, current, dt_s);
  out.distance_remaining_m = fr.distance_remaining_m;
  if (fr.status == control::FollowStatus::kArrived && route_set_ && hold_at_end_) {
    // At the end of the allowed part of the route: wait for the next reservation.
    out.twist = fr.twist;
    out.state = state_ = NavState::kFollowing;
    holding_ = true;
    stuck_.Reset();
    return out;
  }
  if (fr.status == control::FollowStatus::kArrived) {
    out.twist = fr.twist;
    out.state = state_ = NavState::kArrived;
    goal_.reset();
    path_.clear();
    return out;
  }
  const bool may_replan =
      last_replan_utime_ < 0 || (utime - last_replan_utime_) * 1e-6 >= options_.min_replan_interval_s;
  if (fr.status == control::FollowStatus::kOffPath && may_replan) {
    if (!Replan(est.pose, utime, false, &out)) return out;
    fr = follower_.Compute(est.pose, current, dt_s);
  }
  control::AvoidanceRequest request;
  request.desired = fr.twist;
  request.current = current;
  const geometry::Pose2 to_base = est.pose.Inverse();
  request.carrot_base = to_base * fr.lookahead_map;
  request.goal_base = to_base * fr.progress_point_map;
  request.pose = odom_pose_;  // a fixed frame for remembering echoes while going around
  // Furniture legs and other thin things the sonars may miss, from the map.
  if (options_.avoid_map_obstacles)
    request.map_points_base = control::MapObstaclesNear(map_, est.pose, kMapObstacleRadiusM);
  for (const localization::KnownRobot& r : known_robots_) {
    const std::vector<Eigen::Vector2d> outline =
        control::RobotOutlineNear(r.position, r.radius_m, est.pose, model_.radius_m, kMapObstacleRadiusM);
    request.known_points_base.insert(request.known_points_base.end(), outline.begin(), outline.end());
  }
  const control::AvoidanceResult ar = avoidance_.Filter(utime, request, dt_s);
  out.twist = ar.twist;
  out.state = state_ = ar.state == control::AvoidanceState::kClear ? NavState::kFollowing : NavState::kAvoiding;
  if (ar.blocked && may_replan) {
    // On a reserved route what blocks the way is mostly another robot the traffic plan
    // keeps it behind, or the walls of a narrow passage: it waits and replans, and does not
    // give the goal up (the server re-plans or re-dispatches when it makes no progress).
    if (!route_set_ && ++blocked_replans_ > options_.max_blocked_replans) {
      Fail(NavFailure::kBlocked, "path blocked by obstacles the map does not show", &out);
      out.twist = kinematics::LimitTwist(model_.limits, current, {}, dt_s);
      return out;
    }
    Replan(est.pose, utime, true, &out);
  }
  // Held back: the avoidance has changed the path's command (stopped it, or turns it on the
  // spot) and the robot has not got held_back_progress_m away from where that began.
  held_back.Update(utime, ar.state != control::AvoidanceState::kClear, odom_pose_.translation(),
                   options_.held_back_progress_m);
  held_back_ = held_back;
  const bool held_back_too_long = held_back_.HeldFor(utime, options_.max_held_back_s);
  const bool stuck = stuck_.Update(utime, out.twist, odom_pose_);
  if (stuck || held_back_too_long) {
    last_recovery_held_back_ = !stuck;
    held_back_.Reset();
    if (++stuck_recoveries_ > options_.max_stuck_recoveries) {
      Fail(NavFailure::kStuck,
           last_recovery_held_back_ ? "no progress despite recoveries: held back by the sonar avoidance"
                                    : "no progress despite recoveries",
           &out);
      out.twist = kinematics::LimitTwist(model_.limits, current, {}, dt_s);
      return out;
    }
    recovery_ = stuck_.Hint();
    recovery_start_utime_ = utime;
    out.state = state_ = NavState::kStuck;
  }
  return out;
}

}  // namespace sonarfleet::navigation
