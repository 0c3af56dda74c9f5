#include "tools/load/fleet_load.h"

#include <algorithm>
#include <cmath>
#include <sonarfleet/heartbeat_t.hpp>
#include <sonarfleet/robot_directive_t.hpp>
#include <sonarfleet/robot_status_t.hpp>
#include <sonarfleet/task_status_t.hpp>
#include <sonarfleet/task_t.hpp>
#include <unistd.h>

#include "core/bridge/channels.h"
#include "core/bridge/decode.h"
#include "core/bridge/sensor_conversions.h"

namespace sonarfleet::tools {
namespace {

namespace ch = bridge::channels;

int64_t PeriodUs(double hz) { return static_cast<int64_t>(std::llround(1e6 / hz)); }

}  // namespace

LatencyStats Summarize(std::vector<double> v) {
  LatencyStats s;
  s.count = static_cast<int>(v.size());
  if (v.empty()) return s;
  std::sort(v.begin(), v.end());
  auto at = [&](double q) { return v[std::min(v.size() - 1, static_cast<size_t>(q * (v.size() - 1) + 0.5))]; };
  s.p50_s = at(0.5);
  s.p99_s = at(0.99);
  s.max_s = v.back();
  return s;
}

FleetLoad::FleetLoad(lcm::LCM& lcm, const FleetLoadOptions& options, std::vector<geometry::Pose2> poses,
                     std::vector<Eigen::Vector2d> targets, std::optional<security::FleetKey> operator_key,
                     Clock clock, int64_t start_utime)
    : lcm_(lcm), options_(options), targets_(std::move(targets)), clock_(std::move(clock)), start_(start_utime) {
  for (int i = 0; i < options_.robots; ++i) {
    Robot r;
    r.id = options_.id_prefix + std::to_string(i);
    r.pose = poses.empty() ? geometry::Pose2() : poses[i % poses.size()];
    index_[r.id] = i;
    robots_.push_back(r);
  }
  if (operator_key && !targets_.empty() && options_.task_rate_hz > 0)
    signer_ = std::make_unique<bridge::Signer>(*operator_key, start_utime);
  // LCM drops a message when a subscription already holds 30 unhandled ones (its default
  // queue capacity): the server sends every robot's directive in one burst.
  const int capacity = std::max(1000, 4 * options_.robots);
  lcm_.subscribe(ch::RobotRegex(ch::kind::kDirective), &FleetLoad::OnDirective, this)->setQueueCapacity(capacity);
  lcm_.subscribe(ch::kTaskStatus, &FleetLoad::OnTaskStatus, this)->setQueueCapacity(capacity);
}

void FleetLoad::Tick(int64_t utime) {
  const int n = options_.robots;
  if (n == 0) return;
  // Slot s belongs to robot s % n and is due at start + s * period / n.
  const int64_t status_period = PeriodUs(options_.status_rate_hz);
  while (start_ + status_slot_ * status_period / n <= utime) {
    PublishStatus(robots_[status_slot_ % n], start_ + status_slot_ * status_period / n);
    ++status_slot_;
  }
  const int64_t hb_period = PeriodUs(1.0 / options_.heartbeat_period_s);
  while (start_ + heartbeat_slot_ * hb_period / n <= utime) {
    PublishHeartbeat(robots_[heartbeat_slot_ % n], start_ + heartbeat_slot_ * hb_period / n);
    ++heartbeat_slot_;
  }
  if (signer_) {
    const int64_t task_period = PeriodUs(options_.task_rate_hz);
    while (start_ + (task_slot_ + 1) * task_period <= utime) {
      ++task_slot_;
      SubmitTask(start_ + task_slot_ * task_period);
    }
  }
}

void FleetLoad::PublishStatus(Robot& r, int64_t utime) {
  if (!r.task_id.empty() && !r.arrived && (utime - r.task_start) * 1e-6 >= options_.task_drive_s) {
    r.arrived = true;
    r.pose = {r.target.x(), r.target.y(), r.pose.theta};
    if (auto it = tasks_.find(r.task_id); it != tasks_.end() && it->second.arrived < 0) it->second.arrived = utime;
  }
  robot_status_t s{};
  s.utime = utime;
  s.robot_id = r.id;
  s.pose = bridge::ToLcm(r.pose);
  const double var[9] = {0.01, 0, 0, 0, 0.01, 0, 0, 0, 0.003};
  std::copy(var, var + 9, s.covariance);
  const bool driving = !r.task_id.empty() && !r.arrived;
  s.v_mps = driving ? 0.3 : 0.0;
  s.omega_radps = 0.0;
  s.localization_state = robot_status_t::LOC_LOCALIZED;
  s.navigation_state = r.task_id.empty() ? robot_status_t::NAV_IDLE
                                         : (r.arrived ? robot_status_t::NAV_ARRIVED : robot_status_t::NAV_FOLLOWING);
  s.task_id = r.task_id;
  s.error_code = robot_status_t::ERROR_NONE;
  s.map_version = 1;
  s.battery_fraction = 0.8f;
  s.distance_travelled_m = 0.0;
  // What an agent reports: its rejected-input counters and goals reached.
  for (const char* name : {"goals_reached", "bad_signature", "malformed"}) {
    counter_t c;
    c.name = name;
    c.value = 0;
    s.counters.push_back(c);
  }
  s.num_counters = static_cast<int32_t>(s.counters.size());
  if (lcm_.publish(ch::Status(r.id), &s) != 0) ++publish_errors_;
  ++statuses_total_;
  if (InWindow(utime)) ++statuses_;
}

void FleetLoad::PublishHeartbeat(Robot& r, int64_t utime) {
  heartbeat_t h{};
  h.utime = utime;
  h.process = "fleet-agent";
  h.robot_id = r.id;
  h.host = "fleet-load";
  h.pid = static_cast<int32_t>(getpid());
  h.seq = ++r.seq;
  h.uptime_s = (utime - start_) * 1e-6;
  h.version = "fleet-load";
  lcm_.publish(ch::kHeartbeat, &h);
  if (InWindow(utime)) ++heartbeats_;
}

void FleetLoad::SubmitTask(int64_t utime) {
  const Eigen::Vector2d& p = targets_[(task_slot_ - 1) % targets_.size()];
  task_t t{};
  t.utime = utime;
  t.task_id = "load-t" + std::to_string(task_slot_);
  t.priority = 0;
  t.target = bridge::ToLcm(geometry::Pose2(p.x(), p.y(), 0.0));
  t.tolerance_xy_m = 0.3;
  t.tolerance_theta_rad = 3.2;
  t.robot_id = "";
  t.deadline_utime = 0;
  t.description = "fleet-load";
  signer_->Sign(&t, utime);
  tasks_[t.task_id].submitted = utime;
  lcm_.publish(ch::kTaskSubmit, &t);
  if (InWindow(utime)) ++tasks_sent_;
}

void FleetLoad::OnDirective(const lcm::ReceiveBuffer* rbuf, const std::string& channel) {
  const int64_t now = clock_();
  const auto id = ch::RobotIdFromChannel(ch::kind::kDirective, channel);
  auto d = bridge::Decode<robot_directive_t>(rbuf, channel);
  auto it = id ? index_.find(*id) : index_.end();
  if (it == index_.end()) return;  // another fleet's robot
  if (!d || d->robot_id != *id) {
    ++bad_directives_;
    return;
  }
  Robot& r = robots_[it->second];
  if (InWindow(now)) {
    ++directives_;
    ++r.directives;
    const int64_t since = r.last_directive >= 0 ? std::max(r.last_directive, window_start_) : window_start_;
    r.max_gap_s = std::max(r.max_gap_s, (now - since) * 1e-6);
    directive_age_s_.push_back((now - d->utime) * 1e-6);
  }
  r.last_directive = now;
  const bool run = d->has_task && d->mode == robot_directive_t::MODE_RUN;
  if (run && d->task.task_id != r.task_id) {
    r.task_id = d->task.task_id;
    r.target = {d->task.target.x_m, d->task.target.y_m};
    r.task_start = now;
    r.arrived = false;
    if (auto t = tasks_.find(r.task_id); t != tasks_.end() && t->second.first_directive < 0)
      t->second.first_directive = now;
  } else if (!d->has_task && r.arrived) {
    r.task_id.clear();  // the server took note of the arrival
    r.arrived = false;
  }
}

void FleetLoad::OnTaskStatus(const lcm::ReceiveBuffer* rbuf, const std::string& channel) {
  auto s = bridge::Decode<task_status_t>(rbuf, channel);
  if (!s || s->state != task_status_t::TASK_SUCCEEDED) return;
  auto it = tasks_.find(s->task_id);
  if (it != tasks_.end() && it->second.succeeded < 0) it->second.succeeded = clock_();
}

void FleetLoad::StartWindow(int64_t utime) {
  window_start_ = utime;
  window_end_ = -1;
}

void FleetLoad::EndWindow(int64_t utime) { window_end_ = utime; }

FleetLoadReport FleetLoad::Report() const {
  FleetLoadReport out;
  const int64_t end = window_end_ >= 0 ? window_end_ : clock_();
  out.window_s = (end - window_start_) * 1e-6;
  out.robots = options_.robots;
  out.statuses_sent = statuses_;
  out.statuses_sent_total = statuses_total_;
  out.publish_errors = publish_errors_;
  out.heartbeats_sent = heartbeats_;
  out.tasks_sent = tasks_sent_;
  out.status_expected = options_.robots * options_.status_rate_hz * out.window_s;
  out.directives = directives_;
  out.directives_wrong_robot = bad_directives_;
  out.directive_hz_min = robots_.empty() ? 0 : 1e9;
  for (const Robot& r : robots_) {
    const double hz = out.window_s > 0 ? r.directives / out.window_s : 0;
    out.directive_hz_min = std::min(out.directive_hz_min, hz);
    out.directive_hz_mean += hz / robots_.size();
    if (r.directives == 0) ++out.robots_without_directive;
    // The interval from the last directive to the window's end counts as a gap too.
    const int64_t last = r.last_directive >= 0 ? std::max(r.last_directive, window_start_) : window_start_;
    out.directive_gap_max_s = std::max({out.directive_gap_max_s, r.max_gap_s, (end - last) * 1e-6});
  }
  out.directive_age = Summarize(directive_age_s_);
  std::vector<double> assign, done;
  const int64_t old_enough = end - static_cast<int64_t>((options_.task_drive_s + 3.0) * 1e6);
  for (const auto& [id, t] : tasks_) {
    if (t.first_directive >= 0 && InWindow(t.first_directive)) assign.push_back((t.first_directive - t.submitted) * 1e-6);
    if (t.succeeded >= 0 && InWindow(t.succeeded)) {
      ++out.tasks_done;
      if (t.arrived >= 0) done.push_back((t.succeeded - t.arrived) * 1e-6);
    }
    if (InWindow(t.submitted) && t.submitted < old_enough && t.succeeded < 0) ++out.tasks_unfinished;
  }
  out.assign_latency = Summarize(assign);
  out.done_latency = Summarize(done);
  return out;
}

}  // namespace sonarfleet::tools
