#include "fleet-server/node/fleet_server_node.h"

#include <cmath>
#include <limits>
#include <cstdio>
#include <sonarfleet/robot_directive_t.hpp>
#include <sonarfleet/robot_status_t.hpp>
#include <sonarfleet/sim_clock_t.hpp>
#include <sonarfleet/task_command_t.hpp>
#include <sonarfleet/task_status_t.hpp>
#include <sonarfleet/task_t.hpp>

#include "core/bridge/channels.h"
#include "core/bridge/decode.h"
#include "core/bridge/sensor_conversions.h"
#include "core/fleet/assignment.h"
#include "core/fleet/dispatcher.h"

namespace sonarfleet::server {
namespace {

namespace ch = bridge::channels;
using fleet::TaskState;

int8_t ToLcm(TaskState s) {
  switch (s) {
    case TaskState::kQueued: return task_status_t::TASK_QUEUED;
    case TaskState::kAssigned: return task_status_t::TASK_ASSIGNED;
    case TaskState::kActive: return task_status_t::TASK_ACTIVE;
    case TaskState::kPaused: return task_status_t::TASK_PAUSED;
    case TaskState::kDone: return task_status_t::TASK_SUCCEEDED;
    case TaskState::kFailed: return task_status_t::TASK_FAILED;
    case TaskState::kCanceled: return task_status_t::TASK_CANCELED;
  }
  return task_status_t::TASK_UNKNOWN;
}

bool Finite(const pose2d_t& p) { return std::isfinite(p.x_m) && std::isfinite(p.y_m) && std::isfinite(p.theta_rad); }

task_t TaskToLcm(const fleet::TaskRecord& t) {
  task_t m{};
  m.utime = t.submit_utime;
  m.task_id = t.spec.id;
  m.priority = t.spec.priority;
  m.target = bridge::ToLcm(t.spec.target);
  m.tolerance_xy_m = t.spec.tolerance_xy_m;
  m.tolerance_theta_rad = t.spec.tolerance_theta_rad;
  m.robot_id = t.spec.robot_id;
  m.deadline_utime = t.spec.deadline_utime;
  m.description = t.spec.description;
  return m;
}

}  // namespace

FleetServerNode::FleetServerNode(lcm::LCM& lcm, const grid::OccupancyGrid& map, io::TaskStore* store,
                                 const FleetServerOptions& options, int64_t signer_start_seq)
    : lcm_(lcm),
      store_(store),
      options_(options),
      costmap_(map, options.costmap),
      landmarks_(costmap_),
      planner_(costmap_, &landmarks_),
      dispatch_costs_(costmap_, planner_),
      book_(options.tasks),
      health_(options.health),
      verifier_(options.keys, options.replay) {
  if (const security::FleetKey* key = options_.keys.FirstWithRole(security::KeyRole::kServer))
    signer_ = std::make_unique<bridge::Signer>(*key, signer_start_seq);
  map_service_ = std::make_unique<MapService>(lcm_, signer_.get(), options_.map_service);
  map_service_->SetMap(map, 1, options_.map_description);
  traffic_ = std::make_unique<TrafficService>(costmap_, options_.traffic);
  if (store_) {
    if (auto s = store_->Load(&book_); !s) {
      std::fprintf(stderr, "fleet-server: %s\n", s.error().c_str());
      rejected_.Increment("store_error");
    }
  }
  // LCM drops a message when a subscription already holds 30 unhandled ones (its default
  // queue capacity): with 200 robots that is 15 ms of STATUS, less than one dispatch or one
  // burst of directives (docs/server-scale.md). Room for a second of 1000 robots instead.
  constexpr int kQueueCapacity = 10000;
  lcm_.subscribe(ch::kTaskSubmit, &FleetServerNode::OnTaskSubmit, this)->setQueueCapacity(kQueueCapacity);
  lcm_.subscribe(ch::kTaskCommand, &FleetServerNode::OnTaskCommand, this)->setQueueCapacity(kQueueCapacity);
  lcm_.subscribe(ch::RobotRegex(ch::kind::kStatus), &FleetServerNode::OnStatus, this)->setQueueCapacity(kQueueCapacity);
  lcm_.subscribe(ch::kSimClock, &FleetServerNode::OnClock, this);
}

void FleetServerNode::Save() {
  if (!store_) return;
  if (auto s = store_->SaveChanges(book_); !s) {
    rejected_.Increment("store_error");
    std::fprintf(stderr, "fleet-server: %s\n", s.error().c_str());
  }
}

void FleetServerNode::OnClock(const lcm::ReceiveBuffer* rbuf, const std::string& channel) {
  auto c = bridge::Decode<sim_clock_t>(rbuf, channel);
  if (!c) {
    rejected_.Increment("malformed");
    return;
  }
  sim_utime_ = std::max(sim_utime_, c->utime);
}

void FleetServerNode::PublishRejected(const std::string& task_id, int8_t reason, const std::string& detail,
                                      int64_t utime) {
  // A rejected copy of a task we have (a replay, a forgery) must not make listeners
  // believe the real one was rejected: it is only counted.
  if (book_.Find(task_id)) return;
  task_status_t s{};
  s.utime = utime;
  s.task_id = task_id;
  s.state = task_status_t::TASK_REJECTED;
  s.failure_reason = reason;
  s.detail = detail;
  s.distance_remaining_m = -1;
  s.eta_s = -1;
  lcm_.publish(ch::kTaskStatus, &s);
}

void FleetServerNode::OnTaskSubmit(const lcm::ReceiveBuffer* rbuf, const std::string& channel) {
  try {
    auto t = bridge::Decode<task_t>(rbuf, channel);
    if (!t) {
      rejected_.Increment("malformed");
      return;
    }
    const auto v = verifier_.Verify(*t, channel, security::KeyRole::kOperator, Now());
    if (v != security::AuthVerdict::kOk) {
      rejected_.Increment(security::AuthVerdictCounter(v));
      PublishRejected(t->task_id, task_status_t::FAIL_BAD_SIGNATURE, security::AuthVerdictCounter(v), Now());
      return;
    }
    fleet::TaskSpec spec;
    spec.id = t->task_id;
    spec.priority = t->priority;
    spec.target = bridge::FromLcm(t->target);
    spec.tolerance_xy_m = t->tolerance_xy_m;
    spec.tolerance_theta_rad = t->tolerance_theta_rad;
    spec.robot_id = t->robot_id;
    spec.deadline_utime = t->deadline_utime;
    spec.description = t->description;
    if (!Finite(t->target) || !(t->tolerance_xy_m > 0) || !std::isfinite(t->tolerance_theta_rad) || t->task_id.empty() ||
        (!t->robot_id.empty() && !IsValidRobotId(t->robot_id))) {
      rejected_.Increment(Finite(t->target) ? "invalid" : "nan");
      PublishRejected(t->task_id, task_status_t::FAIL_INVALID, "non-finite target, bad tolerance, id or robot", Now());
      return;
    }
    const Eigen::Vector2i cell = costmap_.geometry().WorldToCell(spec.target.translation());
    if (!costmap_.geometry().Contains(cell)) {
      rejected_.Increment("outside_map");
      PublishRejected(spec.id, task_status_t::FAIL_OUTSIDE_MAP, "target outside the map", Now());
      return;
    }
    if (costmap_.Class(cell.x(), cell.y()) != planning::CellClass::kFree) {
      rejected_.Increment("in_obstacle");
      PublishRejected(spec.id, task_status_t::FAIL_IN_OBSTACLE, "target in an obstacle or too close to one", Now());
      return;
    }
    auto added = book_.Submit(spec, Now());
    if (!added) {
      rejected_.Increment("duplicate_id");
      PublishRejected(spec.id, task_status_t::FAIL_DUPLICATE_ID, added.error(), Now());
      return;
    }
    Save();  // durable before it is announced
    if (*added) events_.Increment("tasks_submitted");
    PublishTaskStatus(*book_.Find(spec.id), Now());
  } catch (const std::exception& e) {
    rejected_.Increment("exception");
    std::fprintf(stderr, "fleet-server: %s: %s\n", channel.c_str(), e.what());
  }
}

void FleetServerNode::OnTaskCommand(const lcm::ReceiveBuffer* rbuf, const std::string& channel) {
  try {
    auto c = bridge::Decode<task_command_t>(rbuf, channel);
    if (!c) {
      rejected_.Increment("malformed");
      return;
    }
    const auto v = verifier_.Verify(*c, channel, security::KeyRole::kOperator, Now());
    if (v != security::AuthVerdict::kOk) {
      rejected_.Increment(security::AuthVerdictCounter(v));
      return;
    }
    std::vector<std::string> ids;
    if (!c->task_id.empty()) {
      ids.push_back(c->task_id);
    } else if (!c->robot_id.empty()) {
      if (const auto* t = book_.TaskOf(c->robot_id)) ids.push_back(t->spec.id);
    } else {
      for (const auto& [id, t] : book_.tasks())
        if (!fleet::IsFinished(t.state)) ids.push_back(id);
    }
    for (const auto& id : ids) {
      Status s = OkStatus();
      switch (c->command) {
        case task_command_t::CMD_CANCEL: s = book_.Cancel(id, Now(), "canceled by the operator"); break;
        case task_command_t::CMD_PAUSE: s = book_.Pause(id, Now()); break;
        case task_command_t::CMD_RESUME: s = book_.Resume(id, Now()); break;
        default: s = Status::Failure("unknown command");
      }
      if (!s) rejected_.Increment("bad_command");
    }
    Save();
    for (const auto& id : ids)
      if (const auto* t = book_.Find(id)) PublishTaskStatus(*t, Now());
  } catch (const std::exception& e) {
    rejected_.Increment("exception");
  }
}

void FleetServerNode::OnStatus(const lcm::ReceiveBuffer* rbuf, const std::string& channel) {
  events_.Increment("status_received");  // every STATUS handled; the scale benchmark compares it to what was sent
  try {
    const auto id = ch::RobotIdFromChannel(ch::kind::kStatus, channel);
    auto s = bridge::Decode<robot_status_t>(rbuf, channel);
    if (!s || !id) {
      rejected_.Increment("malformed");
      return;
    }
    if (s->robot_id != *id) {
      rejected_.Increment("wrong_robot");
      return;
    }
    if (!Finite(s->pose)) {
      rejected_.Increment("nan");
      return;
    }
    Robot& r = robots_[*id];
    r.view = {*id, bridge::FromLcm(s->pose)};
    r.localized = s->localization_state == robot_status_t::LOC_LOCALIZED;
    r.reported_task = s->task_id;
    r.nav_state = s->navigation_state;
    if (s->error_code == robot_status_t::ERROR_NO_CALIBRATION && r.error_code != s->error_code) {
      std::fprintf(stderr, "fleet-server: robot %s has no calibration (%s): no task is assigned to it\n",
                   id->c_str(), s->error_detail.c_str());
      events_.Increment("robot_no_calibration");
    }
    r.error_code = s->error_code;
    r.error_detail = s->error_detail;
    fleet::RobotReport report;
    report.utime = s->utime;
    report.localized = r.localized;
    report.lost = s->localization_state == robot_status_t::LOC_LOST;
    report.stuck = s->navigation_state == robot_status_t::NAV_STUCK && s->task_id.empty();
    health_.OnReport(*id, report);
  } catch (const std::exception& e) {
    rejected_.Increment("exception");
  }
}

double FleetServerNode::PathCost(const geometry::Pose2& from, const geometry::Pose2& to) {
  return dispatch_costs_.Cost(from.translation(), to.translation());
}

void FleetServerNode::FollowReports(int64_t utime) {
  // What each robot says about its task.
  for (auto& [id, r] : robots_) {
    const fleet::TaskRecord* t = book_.TaskOf(id);
    if (t && t->state == TaskState::kAssigned && r.error_code == robot_status_t::ERROR_NO_CALIBRATION) {
      book_.Requeue(t->spec.id, "robot " + id + " has no calibration", utime);  // it will not take it up
      events_.Increment("tasks_requeued");
      continue;
    }
    if (!t || r.reported_task != t->spec.id) continue;
    if (r.nav_state == robot_status_t::NAV_ARRIVED) {
      book_.Finish(t->spec.id, true, "", utime);
      events_.Increment("tasks_done");
    } else if (r.nav_state == robot_status_t::NAV_STUCK && r.error_code != robot_status_t::ERROR_NONE) {
      book_.Requeue(t->spec.id, id + ": " + r.error_detail, utime);
      events_.Increment("tasks_requeued");
    } else if (t->state == TaskState::kAssigned) {
      book_.MarkActive(t->spec.id, utime);
    }
  }
  // Active tasks that make no progress.
  std::vector<std::pair<std::string, std::string>> jammed;  // task, robot
  for (auto& [id, r] : robots_) {
    const fleet::TaskRecord* t = book_.TaskOf(id);
    if (!t || t->state != TaskState::kActive) {
      r.progress_task.clear();
      continue;
    }
    const double d = (r.view.pose.translation() - t->spec.target.translation()).norm();
    // Waiting for another robot to pass is not a jam.
    if (r.progress_task != t->spec.id || d < r.best_distance_m - options_.progress_m || traffic_->Waiting(id)) {
      r.progress_task = t->spec.id;
      r.best_distance_m = d;
      r.best_utime = utime;
    } else if ((utime - r.best_utime) * 1e-6 > options_.no_progress_timeout_s) {
      jammed.emplace_back(t->spec.id, id);
      r.progress_task.clear();
    }
  }
  for (const auto& [task, robot] : jammed) {
    book_.Requeue(task, "robot " + robot + " made no progress", utime);
    events_.Increment("tasks_no_progress");
  }
  // Robots that went silent, lost or stuck: their tasks go to someone else.
  for (const auto& change : health_.Evaluate(utime)) {
    std::fprintf(stderr, "fleet-server: robot %s is %s (was %s)\n", change.robot_id.c_str(),
                 fleet::HealthName(change.to), fleet::HealthName(change.from));
    events_.Increment(std::string("robot_") + fleet::HealthName(change.to));
    const bool unfit = change.to == fleet::Health::kSilent || change.to == fleet::Health::kLost ||
                       change.to == fleet::Health::kStuck;
    if (!unfit) continue;
    if (const fleet::TaskRecord* t = book_.TaskOf(change.robot_id)) {
      if (t->state == TaskState::kPaused) continue;
      book_.Requeue(t->spec.id, "robot " + change.robot_id + " is " + fleet::HealthName(change.to), utime);
      events_.Increment("tasks_requeued");
    }
  }
  // Assigned but never taken up.
  std::vector<std::string> late;
  for (const auto& [id, t] : book_.tasks())
    if (t.state == TaskState::kAssigned && (utime - t.updated_utime) * 1e-6 > options_.assigned_timeout_s)
      late.push_back(id);
  for (const auto& id : late) book_.Requeue(id, "robot did not take the task up", utime);
  const auto expired = book_.ExpireDeadlines(utime);
  for (size_t i = 0; i < expired.size(); ++i) events_.Increment("tasks_expired");
}

void FleetServerNode::Dispatch(int64_t utime) {
  std::vector<fleet::RobotView> free;
  for (const auto& [id, r] : robots_)
    if (health_.HealthOf(id) == fleet::Health::kOk && !book_.TaskOf(id) &&
        r.error_code != robot_status_t::ERROR_NO_CALIBRATION)  // it would not take the task
      free.push_back(r.view);
  if (free.empty()) return;
  const auto queue = book_.Queue();
  if (queue.empty()) return;
  const auto plan = fleet::PlanDispatch(free, queue, [&](const fleet::RobotView& r, const fleet::TaskSpec& t) {
    // A robot whose status still says it failed this very task ignores it as a repeat until
    // an idle directive has cleared that (the next one it gets): not until then.
    const auto it = robots_.find(r.id);
    if (it != robots_.end() && it->second.reported_task == t.id && it->second.nav_state == robot_status_t::NAV_STUCK)
      return fleet::kInfeasible;
    return PathCost(r.pose, t.target);
  });
  for (const auto& d : plan) {
    if (book_.Assign(d.task_id, d.robot_id, utime)) events_.Increment("assignments");
  }
}

void FleetServerNode::UpdateTraffic(int64_t utime) {
  std::vector<TrafficRobot> robots;
  for (const auto& [id, r] : robots_) {
    TrafficRobot tr;
    tr.robot_id = id;
    tr.position = r.view.pose.translation();
    tr.held_back = r.nav_state == robot_status_t::NAV_AVOIDING || r.nav_state == robot_status_t::NAV_STUCK;
    if (const fleet::TaskRecord* t = book_.TaskOf(id); t && t->state != TaskState::kPaused) {
      tr.goal = t->spec.target.translation();
      tr.task_id = t->spec.id;
      tr.priority = t->spec.priority;
      tr.since_utime = t->submit_utime;
    }
    robots.push_back(tr);
  }
  const Counters before = traffic_->counters();
  traffic_->Update(utime, robots);
  // The traffic counters show in the server's events (traffic_replans, traffic_yields, ...).
  for (const auto& [name, value] : traffic_->counters().all())
    if (const int64_t by = value - before.Get(name); by != 0) events_.Increment("traffic_" + name, by);
  // One line per deadlock broken (tests/fleet_run.sh counts them: `deadlocks`).
  if (traffic_->counters().Get("deadlocks") != before.Get("deadlocks"))
    std::fprintf(stderr, "fleet-server: traffic deadlock %s\n", traffic_->last_deadlock().c_str());
}

void FleetServerNode::PublishTaskStatus(const fleet::TaskRecord& t, int64_t utime) {
  task_status_t s{};
  s.utime = utime;
  s.task_id = t.spec.id;
  s.robot_id = t.robot_id;
  s.state = ToLcm(t.state);
  s.failure_reason = t.state == TaskState::kFailed ? task_status_t::FAIL_STUCK : task_status_t::FAIL_NONE;
  if (t.state == TaskState::kFailed && t.reason == "deadline passed") s.failure_reason = task_status_t::FAIL_DEADLINE;
  s.detail = t.reason;
  s.distance_remaining_m = -1;
  s.eta_s = -1;
  if (auto it = robots_.find(t.robot_id); it != robots_.end() && !fleet::IsFinished(t.state)) {
    s.distance_remaining_m = (it->second.view.pose.translation() - t.spec.target.translation()).norm();
    s.eta_s = s.distance_remaining_m / options_.nominal_speed_mps;
  }
  s.attempts = t.attempts;
  s.task = TaskToLcm(t);
  lcm_.publish(ch::kTaskStatus, &s);
  published_state_[t.spec.id] = fleet::TaskStateName(t.state);
}

void FleetServerNode::PublishDirectives(int64_t utime) {
  if (!signer_) return;
  // Where the localized robots are, for the speed cap near another one (a robot's own
  // position, at distance 0, does not count in ProximitySpeedCap).
  std::vector<Eigen::Vector2d> localized;
  for (const auto& [id, r] : robots_)
    if (r.localized) localized.push_back(r.view.pose.translation());
  for (const auto& [id, r] : robots_) {
    robot_directive_t d{};
    d.utime = utime;
    d.robot_id = id;
    d.mode = robot_directive_t::MODE_IDLE;
    d.map_version = map_service_->version();
    traffic_->Fill(id, &d);
    if (r.localized) d.max_v_mps = fleet::ProximitySpeedCap(r.view.pose, localized, options_.proximity_speed);
    if (const fleet::TaskRecord* t = book_.TaskOf(id)) {
      d.mode = t->state == TaskState::kPaused ? robot_directive_t::MODE_PAUSE : robot_directive_t::MODE_RUN;
      d.has_task = true;
      d.task = TaskToLcm(*t);
    }
    signer_->Sign(&d, utime);
    lcm_.publish(ch::Directive(id), &d);
  }
}

void FleetServerNode::Tick(int64_t utime) {
  // The clock went back: the server ran on the wall clock until the simulator's SIM_CLOCK
  // arrived (or the simulator restarted). Schedules set on the old clock would never come
  // due again, and no robot would get a directive.
  if (utime < now_utime_) next_directives_ = next_task_status_ = utime;
  now_utime_ = utime;
  const size_t before = book_.history().size();
  FollowReports(utime);
  Dispatch(utime);
  UpdateTraffic(utime);
  if (book_.history().size() != before) Save();
  // Every change at once, then all unfinished tasks at 1 Hz.
  for (const auto& [id, t] : book_.tasks()) {
    auto it = published_state_.find(id);
    if (it == published_state_.end() || it->second != fleet::TaskStateName(t.state)) PublishTaskStatus(t, utime);
  }
  if (utime >= next_task_status_) {
    for (const auto& [id, t] : book_.tasks())
      if (!fleet::IsFinished(t.state)) PublishTaskStatus(t, utime);
    next_task_status_ = utime + static_cast<int64_t>(options_.task_status_period_s * 1e6);
  }
  map_service_->Tick(utime);
  if (utime >= next_directives_) {
    PublishDirectives(utime);
    next_directives_ = utime + static_cast<int64_t>(options_.directive_period_s * 1e6);
  }
}

}  // namespace sonarfleet::server
