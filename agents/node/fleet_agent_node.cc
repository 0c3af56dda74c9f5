#include "agents/node/fleet_agent_node.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sonarfleet/calibration_t.hpp>
#include <sonarfleet/drive_command_t.hpp>
#include <sonarfleet/odometry_t.hpp>
#include <sonarfleet/particle_cloud_t.hpp>
#include <sonarfleet/path_t.hpp>
#include <sonarfleet/robot_directive_t.hpp>
#include <sonarfleet/robot_status_t.hpp>
#include <sonarfleet/sim_clock_t.hpp>
#include <sonarfleet/sonar_scan_t.hpp>

#include "core/bridge/calibration_conversions.h"
#include "core/bridge/channels.h"
#include "core/bridge/decode.h"
#include "core/bridge/sensor_conversions.h"
#include "core/kinematics/velocity_limits.h"

namespace sonarfleet::agents {

namespace ch = bridge::channels;
using navigation::NavState;

namespace {

constexpr char kYieldGoalId[] = "(yield)";  // an idle robot moving out of another's way

// True when `tail` is the end of `all` (the server drops waypoints the robot has entered).
bool IsSuffix(const std::vector<Eigen::Vector2d>& tail, const std::vector<Eigen::Vector2d>& all) {
  if (tail.size() > all.size()) return false;
  const size_t off = all.size() - tail.size();
  for (size_t i = 0; i < tail.size(); ++i)
    if ((tail[i] - all[off + i]).norm() > 0.01) return false;
  return true;
}

int8_t ToLcm(localization::MclState s) {
  switch (s) {
    case localization::MclState::kUninitialized: return robot_status_t::LOC_INITIALIZING;
    case localization::MclState::kGlobal: return robot_status_t::LOC_LOST;
    case localization::MclState::kConverging: return robot_status_t::LOC_CONVERGING;
    case localization::MclState::kLocalized: return robot_status_t::LOC_LOCALIZED;
    case localization::MclState::kLost: return robot_status_t::LOC_LOST;
  }
  return robot_status_t::LOC_UNKNOWN;
}

int8_t ToLcm(NavState s, bool stopped) {
  if (stopped) return robot_status_t::NAV_STOPPED;
  switch (s) {
    case NavState::kIdle: return robot_status_t::NAV_IDLE;
    case NavState::kLocalizing: return robot_status_t::NAV_IDLE;
    case NavState::kFollowing: return robot_status_t::NAV_FOLLOWING;
    case NavState::kAvoiding: return robot_status_t::NAV_AVOIDING;
    case NavState::kStuck: return robot_status_t::NAV_STUCK;
    case NavState::kPaused: return robot_status_t::NAV_PAUSED;
    case NavState::kArrived: return robot_status_t::NAV_ARRIVED;
    case NavState::kFailed: return robot_status_t::NAV_IDLE;
  }
  return robot_status_t::NAV_UNKNOWN;
}

int8_t ErrorCode(navigation::NavFailure f) {
  switch (f) {
    case navigation::NavFailure::kNone: return robot_status_t::ERROR_NONE;
    case navigation::NavFailure::kInvalidGoal: return robot_status_t::ERROR_PLAN_FAILED;
    case navigation::NavFailure::kGoalOutsideMap: return robot_status_t::ERROR_GOAL_OUTSIDE_MAP;
    case navigation::NavFailure::kGoalInObstacle: return robot_status_t::ERROR_GOAL_IN_OBSTACLE;
    case navigation::NavFailure::kUnreachable: return robot_status_t::ERROR_PLAN_FAILED;
    case navigation::NavFailure::kStuck: return robot_status_t::ERROR_STUCK;
    case navigation::NavFailure::kBlocked: return robot_status_t::ERROR_STUCK;
  }
  return robot_status_t::ERROR_INTERNAL;
}

}  // namespace

FleetAgentNode::FleetAgentNode(lcm::LCM& lcm, const robot::RobotModel& model, const grid::OccupancyGrid& map,
                               std::shared_ptr<const localization::SonarRangeTable> table,
                               const FleetAgentOptions& options)
    : lcm_(lcm),
      nominal_(model),
      model_(model),
      options_(options),
      localizer_(table, model, options.localizer, options.seed),
      navigator_(map, model, options.navigator, options.seed + 1),
      directive_verifier_(options.fleet_keys, options.replay),
      calibration_verifier_(options.fleet_keys, options.replay),
      drive_channel_(ch::Drive(options.robot_id)) {
  lcm_.subscribe(ch::Odometry(options_.robot_id), &FleetAgentNode::OnOdometry, this);
  lcm_.subscribe(ch::Sonar(options_.robot_id), &FleetAgentNode::OnSonar, this);
  lcm_.subscribe(ch::kSimClock, &FleetAgentNode::OnClock, this);
  lcm_.subscribe(ch::Directive(options_.robot_id), &FleetAgentNode::OnDirective, this);
  if (options_.apply_served_calibration)
    lcm_.subscribe(ch::Calibration(options_.robot_id), &FleetAgentNode::OnCalibration, this);
  if (options_.hear_peers) lcm_.subscribe(ch::RobotRegex(ch::kind::kStatus), &FleetAgentNode::OnPeerStatus, this);
}

void FleetAgentNode::OnPeerStatus(const lcm::ReceiveBuffer* rbuf, const std::string& channel) {
  try {
    const auto id = ch::RobotIdFromChannel(ch::kind::kStatus, channel);
    if (id && *id == options_.robot_id) return;  // our own
    auto s = bridge::Decode<robot_status_t>(rbuf, channel);
    if (!s || !id || s->robot_id != *id) {
      rejected_.Increment("peer_status_malformed");
      return;
    }
    if (!std::isfinite(s->pose.x_m) || !std::isfinite(s->pose.y_m)) {
      rejected_.Increment("peer_status_nan");
      return;
    }
    if (s->localization_state != robot_status_t::LOC_LOCALIZED) {
      peers_.erase(*id);  // where it thinks it is may be anywhere
      return;
    }
    peers_[*id] = {{s->pose.x_m, s->pose.y_m}, last_tick_utime_};
  } catch (const std::exception& e) {
    rejected_.Increment("exception");
  }
}

std::vector<localization::KnownRobot> FleetAgentNode::KnownPeers(int64_t utime) const {
  std::vector<localization::KnownRobot> known;
  for (const auto& [id, p] : peers_)
    if ((utime - p.heard_utime) * 1e-6 <= options_.peer_timeout_s) known.push_back({p.position, model_.radius_m});
  return known;
}

void FleetAgentNode::OnOdometry(const lcm::ReceiveBuffer* rbuf, const std::string& channel) {
  try {
    auto msg = bridge::Decode<odometry_t>(rbuf, channel);
    auto odom = msg ? bridge::FromLcm(*msg) : Result<sensors::OdometryMeasurement>::Failure(msg.error());
    if (!odom || msg->robot_id != options_.robot_id) {
      rejected_.Increment(odom ? "robot_id_mismatch" : "malformed");
      return;
    }
    // Re-integrated from the ticks with the model in use (nominal: the driver's own pose).
    if (!tick_odometry_ || tick_odometry_tpr_ != odom->ticks_per_revolution) {
      kinematics::DiffDriveParams p = model_.kinematics;
      p.ticks_per_revolution = odom->ticks_per_revolution;
      tick_odometry_.emplace(p);
      tick_odometry_tpr_ = odom->ticks_per_revolution;
      if (have_odometry_) tick_odometry_->Reset(odom_pose_);
    }
    odom->pose = tick_odometry_->Update(odom->left_ticks, odom->right_ticks);
    if (calibrated_) {
      // The driver reports the twist it executes in nominal terms (the corrected command of
      // ForDriver): what the calibrated wheels make of it.
      const kinematics::Twist t = TwistFromNominalDriver(nominal_.kinematics, model_.kinematics,
                                                         {odom->v_mps, odom->omega_radps});
      odom->v_mps = t.v_mps;
      odom->omega_radps = t.omega_radps;
    }
    last_ticks_left_ = odom->left_ticks;
    last_ticks_right_ = odom->right_ticks;
    if (have_odometry_) distance_m_ += (odom->pose.translation() - odom_pose_.translation()).norm();
    odom_pose_ = odom->pose;
    measured_twist_ = {odom->v_mps, odom->omega_radps};
    have_odometry_ = true;
    localizer_.OnOdometry(*odom);
    navigator_.OnOdometry(*odom);
  } catch (const std::exception& e) {
    rejected_.Increment("exception");
  }
}

void FleetAgentNode::OnSonar(const lcm::ReceiveBuffer* rbuf, const std::string& channel) {
  try {
    auto msg = bridge::Decode<sonar_scan_t>(rbuf, channel);
    auto scan = msg ? bridge::FromLcm(*msg) : Result<sensors::SonarScan>::Failure(msg.error());
    if (!scan || msg->robot_id != options_.robot_id) {
      rejected_.Increment(scan ? "robot_id_mismatch" : "malformed");
      return;
    }
    localizer_.OnSonar(*scan);
    navigator_.OnSonar(*scan);
  } catch (const std::exception& e) {
    rejected_.Increment("exception");
  }
}

void FleetAgentNode::OnClock(const lcm::ReceiveBuffer* rbuf, const std::string& channel) {
  try {
    auto clock = bridge::Decode<sim_clock_t>(rbuf, channel);
    if (!clock) {
      rejected_.Increment("malformed");
      return;
    }
    if (last_clock_utime_ < 0) {
      // From now on the simulator's clock rules. Schedules set on the wall clock (which ran
      // until now) would never come due on sim time: no STATUS would ever be published again.
      last_tick_utime_ = -1;
      next_status_utime_ = next_particles_utime_ = 0;
      navigator_.RestartClock();  // and so would its timers (a wall-clock back-up never ended)
    }
    last_clock_utime_ = std::max(last_clock_utime_, clock->utime);
    if (clock->utime > last_tick_utime_) {
      Tick(clock->utime);
    } else if (clock->utime == last_tick_utime_) {
      PublishDrive(clock->utime);  // a resent tick: the same answer again
    }
  } catch (const std::exception& e) {
    rejected_.Increment("exception");
    std::fprintf(stderr, "fleet-agent %s: %s\n", options_.robot_id.c_str(), e.what());
  }
}

void FleetAgentNode::OnDirective(const lcm::ReceiveBuffer* rbuf, const std::string& channel) {
  try {
    auto d = bridge::Decode<robot_directive_t>(rbuf, channel);
    if (!d) {
      rejected_.Increment("malformed");
      return;
    }
    if (d->robot_id != options_.robot_id) {
      rejected_.Increment("robot_id_mismatch");
      return;
    }
    if (d->auth.key_id == 0 && options_.allow_unsigned_directives) {
      rejected_.Increment("unsigned_accepted");
    } else if (last_tick_utime_ < 0) {
      rejected_.Increment("stale");  // no clock yet to judge freshness by
      return;
    } else if (const auto v = directive_verifier_.Verify(*d, channel, security::KeyRole::kServer, last_tick_utime_);
               v != security::AuthVerdict::kOk) {
      rejected_.Increment(security::AuthVerdictCounter(v));
      return;
    }
    if (!std::isfinite(d->max_v_mps)) {
      rejected_.Increment("nan");
      return;
    }
    if (!TakeRoute(*d)) {
      rejected_.Increment("bad_waypoints");
      return;
    }
    last_directive_utime_ = last_tick_utime_;
    speed_cap_mps_ = d->max_v_mps > 0.0 ? d->max_v_mps : 0.0;
    if (d->map_version > 0) directed_map_version_ = d->map_version;
    if (server_timeout_) {  // the server is back: its directive decides again
      server_timeout_ = false;
      navigator_.SetPaused(false);
    }
    switch (d->mode) {
      case robot_directive_t::MODE_RUN: {
        stopped_ = false;
        navigator_.SetPaused(false);
        if (!d->has_task) {
          rejected_.Increment("run_without_task");
          return;
        }
        const task_t& t = d->task;
        if (t.task_id.empty()) {
          rejected_.Increment("invalid_task");
          return;
        }
        if (t.task_id == task_id_ || t.task_id == finished_task_id_) return;  // stateless repeats
        if (options_.require_calibration && !calibrated_) {
          rejected_.Increment("task_without_calibration");  // reported as ERROR_NO_CALIBRATION
          return;
        }
        navigation::Goal goal;
        goal.id = t.task_id;
        goal.pose = bridge::FromLcm(t.target);
        goal.xy_tolerance_m = t.tolerance_xy_m;
        if (t.tolerance_theta_rad >= 0) goal.yaw_tolerance_rad = t.tolerance_theta_rad;
        std::string why;
        const auto f = navigator_.SetGoal(goal, &why);
        if (f != navigation::NavFailure::kNone) {
          rejected_.Increment("invalid_goal");
          error_code_ = ErrorCode(f);
          error_detail_ = "task " + t.task_id + ": " + why;
          finished_task_id_ = t.task_id;  // failed: don't retry on every repeat
          finished_ok_ = false;
          task_id_.clear();
          return;
        }
        task_id_ = t.task_id;
        route_applied_ = false;  // the new goal has no route yet
        error_code_ = robot_status_t::ERROR_NONE;
        error_detail_.clear();
        break;
      }
      case robot_directive_t::MODE_PAUSE: navigator_.SetPaused(true); break;
      case robot_directive_t::MODE_IDLE:
        // No task for this robot: the server has taken in how the last one ended, so the
        // status stops repeating it, and a later assignment of the same task (a retry after
        // a failure) is new work, not a repeat.
        if (task_id_.empty()) {
          finished_task_id_.clear();
          error_code_ = robot_status_t::ERROR_NONE;
          error_detail_.clear();
        }
        if (!route_.empty()) {
          // No task, but a route: it is in another robot's way and moves aside.
          navigator_.SetPaused(false);
          task_id_.clear();
          stopped_ = false;
          options_.patrol.clear();
          const Eigen::Vector2d end = route_.back();
          const auto& g = navigator_.goal();
          const bool have = g && g->id == kYieldGoalId && (g->pose.translation() - end).norm() < 0.01;
          const bool there = (localizer_.estimate().pose.translation() - end).norm() < 0.3;
          navigation::Goal goal;
          goal.id = kYieldGoalId;
          goal.pose = {end.x(), end.y(), 0.0};
          if (!have && !there && navigator_.SetGoal(goal) == navigation::NavFailure::kNone) route_applied_ = false;
          break;
        }
        [[fallthrough]];
      case robot_directive_t::MODE_STOP:
        navigator_.SetPaused(false);
        navigator_.CancelGoal();
        task_id_.clear();
        stopped_ = d->mode == robot_directive_t::MODE_STOP;
        options_.patrol.clear();  // the server is in charge now
        break;
      default: rejected_.Increment("bad_mode");
    }
  } catch (const std::exception& e) {
    rejected_.Increment("exception");
  }
}

void FleetAgentNode::OnCalibration(const lcm::ReceiveBuffer* rbuf, const std::string& channel) {
  try {
    auto m = bridge::Decode<calibration_t>(rbuf, channel);
    if (!m) {
      rejected_.Increment("calibration_malformed");
      return;
    }
    if (m->auth.key_id == 0 && options_.allow_unsigned_directives) {
      // accepted like an unsigned directive on a bench without a server
    } else if (last_tick_utime_ < 0) {
      return;  // no clock yet to judge freshness by; it comes again within a second
    } else if (const auto v = calibration_verifier_.Verify(*m, channel, security::KeyRole::kServer, last_tick_utime_);
               v != security::AuthVerdict::kOk) {
      rejected_.Increment(std::string("calibration_") + security::AuthVerdictCounter(v));
      return;
    }
    auto record = bridge::FromLcm(*m);
    if (!record) {
      rejected_.Increment("calibration_malformed");
      std::fprintf(stderr, "fleet-agent %s: calibration on %s refused: %s\n", options_.robot_id.c_str(),
                   channel.c_str(), record.error().c_str());
      return;
    }
    ApplyCalibration(*record, channel);
  } catch (const std::exception& e) {
    rejected_.Increment("exception");
  }
}

bool FleetAgentNode::ApplyCalibrationFile(const std::string& path) {
  auto record = io::LoadCalibration(path);
  if (!record) {
    rejected_.Increment("calibration_unreadable");
    std::fprintf(stderr, "fleet-agent %s: calibration refused: %s\n", options_.robot_id.c_str(),
                 record.error().c_str());
    return false;
  }
  return ApplyCalibration(*record, path);
}

bool FleetAgentNode::ApplyCalibration(const io::RobotCalibrationRecord& calibration, const std::string& source) {
  CalibrationCheck check = CheckCalibration(nominal_, options_.robot_id, calibration, options_.calibration_limits);
  if (!check.ok) {
    rejected_.Increment("calibration_" + check.reason);
    // Said once per calibration (the server repeats it every second).
    if (calibration.calibrated_utime != last_refused_calibration_utime_)
      std::fprintf(stderr, "fleet-agent %s: calibration from %s refused (model kept): %s\n", options_.robot_id.c_str(),
                   source.c_str(), check.detail.c_str());
    last_refused_calibration_utime_ = calibration.calibrated_utime;
    return false;
  }
  const bool same = calibrated_ && calibration.calibrated_utime == calibration_utime_ &&
                    SameCalibratedParameters(check.model, model_);
  if (same) return true;  // the served repeat of the calibration in use
  model_ = std::move(check.model);
  calibrated_ = true;
  calibration_utime_ = calibration.calibrated_utime;
  ++calibrations_applied_;
  localizer_.SetMounts(model_.sonar.mounts);  // the particles stay
  if (tick_odometry_) {
    // Dead reckoning on from here with the calibrated wheels, continuing the same frame.
    kinematics::DiffDriveParams p = model_.kinematics;
    p.ticks_per_revolution = tick_odometry_tpr_;
    tick_odometry_.emplace(p);
    tick_odometry_->Reset(odom_pose_);
    tick_odometry_->Update(last_ticks_left_, last_ticks_right_);  // latches the current ticks
  }
  const auto& k = model_.kinematics;
  std::fprintf(stderr,
               "fleet-agent %s: calibration %lld from %s applied: wheels %.5f / %.5f m, baseline %.5f m "
               "(nominal %.5f / %.5f / %.5f), %zu sonar mounts\n",
               options_.robot_id.c_str(), static_cast<long long>(calibration_utime_), source.c_str(),
               k.wheel_radius_left_m, k.wheel_radius_right_m, k.baseline_m, nominal_.kinematics.wheel_radius_left_m,
               nominal_.kinematics.wheel_radius_right_m, nominal_.kinematics.baseline_m, calibration.sonars.size());
  return true;
}

kinematics::Twist FleetAgentNode::ForDriver(const kinematics::Twist& twist) const {
  if (!calibrated_) return twist;
  return TwistForNominalDriver(nominal_.kinematics, model_.kinematics, twist);
}

void FleetAgentNode::SetMap(const grid::OccupancyGrid& map, std::shared_ptr<const localization::SonarRangeTable> table,
                            int64_t version) {
  localizer_.SetTable(std::move(table));
  navigator_.SetMap(map);
  options_.map_version = version;
}

bool FleetAgentNode::TakeRoute(const robot_directive_t& d) {
  const size_t n = static_cast<size_t>(std::max(0, d.num_waypoints));
  if (d.num_waypoints < 0 || d.num_waypoints > robot_directive_t::MAX_NUM_WAYPOINTS || d.waypoints.size() != n ||
      d.reservation_utime.size() != n)
    return false;
  std::vector<Eigen::Vector2d> route;
  for (const pose2d_t& w : d.waypoints) {
    if (!std::isfinite(w.x_m) || !std::isfinite(w.y_m)) return false;
    route.emplace_back(w.x_m, w.y_m);
  }
  route_ = std::move(route);
  route_utime_ = d.reservation_utime;
  return true;
}

void FleetAgentNode::ApplyRoute(int64_t utime) {
  if (route_.empty() || !navigator_.goal()) {
    if (navigator_.has_route()) navigator_.ClearRoute();
    route_applied_ = false;
    return;
  }
  // Enter waypoints[i] only from reservation_utime[i] on: wait at the one before.
  size_t allowed = 0;
  while (allowed < route_.size() && route_utime_[allowed] <= utime) ++allowed;
  std::vector<Eigen::Vector2d> via(route_.begin(), route_.begin() + allowed);
  const bool hold = allowed < route_.size();
  // Waypoints entered drop off the front: the same route allowed to the same waypoint,
  // nothing to re-plan. Anything else is applied at once, a shorter allowed part too: a
  // re-plan that withdraws a permission (a new route whose first waypoint is blocked) must
  // stop the robot; comparing only the allowed parts took the empty one for "all entered"
  // and the robot drove on into the node another now had (docs/traffic.md).
  if (route_applied_ && navigator_.has_route() && IsSuffix(route_, applied_route_) &&
      applied_route_.size() - route_.size() + allowed == applied_allowed_)
    return;
  navigator_.SetRoute(via, hold);
  applied_route_ = route_;
  applied_allowed_ = allowed;
  route_applied_ = true;
}

void FleetAgentNode::StartNextPatrolGoal() {
  if (options_.patrol.empty() || stopped_) return;
  for (size_t attempt = 0; attempt < options_.patrol.size(); ++attempt) {
    const navigation::Goal& g = options_.patrol[patrol_index_++ % options_.patrol.size()];
    if (navigator_.SetGoal(g) == navigation::NavFailure::kNone) {
      task_id_ = g.id;
      return;
    }
  }
}

void FleetAgentNode::Tick(int64_t utime) {
  const double dt = last_tick_utime_ < 0 ? options_.control_period_s : (utime - last_tick_utime_) * 1e-6;
  last_tick_utime_ = utime;
  if (options_.hear_peers) {
    std::vector<localization::KnownRobot> peers = KnownPeers(utime);
    localizer_.SetKnownRobots(peers);
    if (options_.avoid_peers) navigator_.SetKnownRobots(std::move(peers));
  }
  localizer_.Update(utime);
  ReportLocalizationChange(utime);
  if (!server_timeout_ && options_.directive_timeout_s > 0 && last_directive_utime_ >= 0 &&
      utime - last_directive_utime_ > static_cast<int64_t>(options_.directive_timeout_s * 1e6)) {
    server_timeout_ = true;  // safe stop: hold here, keep the task and keep localizing
    navigator_.SetPaused(true);
  }
  if (!navigator_.goal() && task_id_.empty()) StartNextPatrolGoal();
  ApplyRoute(utime);
  const double step_s = std::clamp(dt, 0.001, 0.5);
  const navigation::NavOutput out = navigator_.Step(utime, localizer_.estimate(), measured_twist_, step_s);
  command_ = stopped_ ? kinematics::Twist{} : out.twist;
  if (speed_cap_mps_ > 0.0 && std::abs(command_.v_mps) > speed_cap_mps_) {
    // The directive's cap (traffic), slowing down within the robot's own deceleration.
    command_ = kinematics::LimitTwist(model_.limits, measured_twist_,
                                      kinematics::CapForwardSpeed(command_, speed_cap_mps_), step_s);
  }
  nav_state_ = out.state;
  if (out.state == NavState::kArrived && !task_id_.empty()) {
    ++goals_reached_;
    finished_task_id_ = task_id_;
    finished_ok_ = true;
    task_id_.clear();
  }
  if (out.state == NavState::kFailed && !task_id_.empty()) {
    error_code_ = ErrorCode(out.failure);
    error_detail_ = "task " + task_id_ + ": " + out.detail;
    finished_task_id_ = task_id_;
    finished_ok_ = false;
    task_id_.clear();
  }
  PublishDrive(utime);
  if (out.path_changed) PublishPath(utime);
  if (utime >= next_status_utime_) {
    PublishStatus(utime);
    next_status_utime_ = utime + static_cast<int64_t>(options_.status_period_s * 1e6);
  }
  if (utime >= next_particles_utime_) {
    PublishParticles(utime);
    next_particles_utime_ = utime + static_cast<int64_t>(options_.particles_period_s * 1e6);
  }
}

// One line on stderr per change of localization state, with why a localized robot got lost:
// what a teacher (and a test's log) needs to tell a kidnapping from a crowded room.
void FleetAgentNode::ReportLocalizationChange(int64_t utime) {
  const auto& e = localizer_.estimate();
  const localization::AuditCounts& audits = localizer_.audit_counts();
  const bool switched = audits.switched != reported_audits_.switched ||
                        audits.suspicion_switched != reported_audits_.suspicion_switched;
  if (audits.rejected != reported_audits_.rejected || switched) {
    const auto& a = localizer_.last_audit();
    if (a.rival)
      std::fprintf(stderr, "fleet-agent %s: t=%.1f s %s: (%.2f, %.2f, %.0f deg) fits the last %.1f m of readings %s (by %.1f)\n",
                   options_.robot_id.c_str(), utime * 1e-6,
                   audits.suspicion_switched != reported_audits_.suspicion_switched
                       ? "readings stopped fitting (kidnapped?), to be confirmed again"
                   : switched ? "localized, to be confirmed again"
                              : "not localized yet",
                   a.rival->x, a.rival->y, a.rival->theta * 180.0 / M_PI, a.history_m,
                   a.margin() > 0 ? "better than the estimate" : "about as well as the estimate", a.margin());
  }
  reported_audits_ = audits;
  if (e.state == reported_state_) return;
  const localization::MclState was = reported_state_;
  reported_state_ = e.state;
  if (was != localization::MclState::kLocalized && e.state != localization::MclState::kLocalized) return;
  const char* why = e.state == localization::MclState::kLost ? localization::MclLostReasonName(e.lost_reason)
                    : localizer_.in_doubt() ? "in doubt, the readings stopped fitting (kidnapped?): auditing"
                                            : "";
  std::fprintf(stderr, "fleet-agent %s: t=%.1f s %s (was %s) at (%.2f, %.2f, %.0f deg)%s%s\n",
               options_.robot_id.c_str(), utime * 1e-6, localization::MclStateName(e.state),
               localization::MclStateName(was), e.pose.x, e.pose.y, e.pose.theta * 180.0 / M_PI, *why ? ": " : "", why);
}

void FleetAgentNode::PublishDrive(int64_t utime) {
  const drive_command_t msg = bridge::ToLcm(ForDriver(command_), utime, options_.robot_id);
  lcm_.publish(drive_channel_, &msg);
}

void FleetAgentNode::PublishStatus(int64_t utime) {
  const auto& e = localizer_.estimate();
  robot_status_t s{};
  s.utime = utime;
  s.robot_id = options_.robot_id;
  s.pose = bridge::ToLcm(e.pose);
  for (int i = 0; i < 9; ++i) s.covariance[i] = e.covariance(i / 3, i % 3);
  s.v_mps = measured_twist_.v_mps;
  s.omega_radps = measured_twist_.omega_radps;
  s.localization_state = ToLcm(e.state);
  s.navigation_state = ToLcm(nav_state_, stopped_);
  s.task_id = task_id_;
  // Stateless: until the next task, the status keeps saying how the last one ended, so a
  // server that missed the one status of the arrival still learns it.
  // (kLocalizing without a task: standing still until localized, which must not hide it.)
  const bool at_rest = nav_state_ == NavState::kIdle || nav_state_ == NavState::kArrived ||
                       nav_state_ == NavState::kFailed || nav_state_ == NavState::kLocalizing;
  if (task_id_.empty() && !finished_task_id_.empty() && at_rest && !stopped_) {
    s.task_id = finished_task_id_;
    s.navigation_state = finished_ok_ ? robot_status_t::NAV_ARRIVED : robot_status_t::NAV_STUCK;
  }
  s.error_code = error_code_;
  s.error_detail = error_detail_;
  if (server_timeout_) {
    s.error_code = robot_status_t::ERROR_SERVER_TIMEOUT;
    s.error_detail = "no valid directive for " + std::to_string((utime - last_directive_utime_) / 1000000) +
                     " s: holding position";
  }
  if (options_.require_calibration && !calibrated_ && s.error_code == robot_status_t::ERROR_NONE) {
    s.error_code = robot_status_t::ERROR_NO_CALIBRATION;
    s.error_detail = "no calibration of " + options_.robot_id + " applied yet (--require-calibration): no task taken";
  }
  if (options_.maps_from_server && s.error_code == robot_status_t::ERROR_NONE && directed_map_version_ > 0 &&
      directed_map_version_ != options_.map_version) {
    s.error_code = robot_status_t::ERROR_NO_MAP;
    s.error_detail = "the directive names map version " + std::to_string(directed_map_version_) + ", running on " +
                     std::to_string(options_.map_version) + " until it is fetched and verified";
  }
  s.map_version = options_.map_version;
  s.calibration_utime = calibration_utime_;
  s.battery_fraction = -1.f;
  s.distance_travelled_m = distance_m_;
  for (const auto& [name, value] : rejected_.all()) {
    if (static_cast<int>(s.counters.size()) >= robot_status_t::MAX_NUM_COUNTERS) break;
    counter_t c;
    c.name = name;
    c.value = value;
    s.counters.push_back(c);
  }
  counter_t goals;
  goals.name = "goals_reached";
  goals.value = goals_reached_;
  s.counters.push_back(goals);
  s.num_counters = static_cast<int32_t>(s.counters.size());
  lcm_.publish(ch::Status(options_.robot_id), &s);
}

void FleetAgentNode::PublishParticles(int64_t utime) {
  const auto& ps = localizer_.mcl().particles();
  const std::vector<double> w = localizer_.mcl().Weights();
  particle_cloud_t msg;
  msg.utime = utime;
  msg.robot_id = options_.robot_id;
  msg.num_particles_total = static_cast<int32_t>(ps.size());
  const size_t n = std::min<size_t>(ps.size(), static_cast<size_t>(options_.particles_published));
  const size_t stride = std::max<size_t>(1, ps.size() / std::max<size_t>(1, n));
  double sum = 0.0;
  for (size_t i = 0; i < ps.size() && msg.x_m.size() < n; i += stride) {
    msg.x_m.push_back(ps[i].x);
    msg.y_m.push_back(ps[i].y);
    msg.theta_rad.push_back(ps[i].theta);
    msg.weight.push_back(static_cast<float>(w[i]));
    sum += w[i];
  }
  for (auto& v : msg.weight) v = static_cast<float>(sum > 0 ? v / sum : 0.0);
  msg.num_particles = static_cast<int32_t>(msg.x_m.size());
  lcm_.publish(ch::Particles(options_.robot_id), &msg);
}

void FleetAgentNode::PublishPath(int64_t utime) {
  path_t msg;
  msg.utime = utime;
  msg.robot_id = options_.robot_id;
  msg.task_id = task_id_;
  msg.frame = "map";
  double length = 0.0;
  const auto& path = navigator_.path();
  for (size_t i = 0; i < path.size() && static_cast<int>(i) < path_t::MAX_NUM_POSES; ++i) {
    msg.poses.push_back(bridge::ToLcm(path[i]));
    if (i > 0) length += (path[i].translation() - path[i - 1].translation()).norm();
  }
  msg.num_poses = static_cast<int32_t>(msg.poses.size());
  msg.length_m = length;
  msg.cost = length;
  lcm_.publish(ch::Path(options_.robot_id), &msg);
}

}  // namespace sonarfleet::agents
