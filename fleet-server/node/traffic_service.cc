#include "fleet-server/node/traffic_service.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace sonarfleet::server {

namespace {

std::string GoalKey(const TrafficRobot& r) {
  if (!r.goal) return "";
  char buf[64];
  std::snprintf(buf, sizeof(buf), "@%.2f,%.2f", r.goal->x(), r.goal->y());
  return r.task_id + buf;
}

}  // namespace

TrafficService::TrafficService(const planning::Costmap& costmap, const TrafficServiceOptions& options)
    : options_(options), graph_(costmap, options.traffic) {}

bool TrafficService::NeedsReplan(int64_t utime, const std::vector<TrafficRobot>& robots) {
  if (last_replan_utime_ < 0 || robots.size() != index_.size()) return true;
  bool holding = false;
  for (const TrafficRobot& r : robots) {
    auto it = index_.find(r.robot_id);
    if (it == index_.end() || planned_for_[r.robot_id] != GoalKey(r)) return true;
    const size_t i = it->second;
    const fleet::RobotPlan& p = plan_.robots[i];
    if (p.outcome == fleet::PlanOutcome::kPlanned || p.outcome == fleet::PlanOutcome::kYielding) {
      if (!execution_.Observe(i, r.position)) deviated_ = true;
    } else if (!p.nodes.empty() && !graph_.InConflict(graph_.NodeAt(r.position), p.nodes.front())) {
      deviated_ = true;  // an idle robot moved (it localized, or was pushed)
    }
    holding |= p.outcome == fleet::PlanOutcome::kHolding;
    // A robot with a task that was moved aside: plan it to its goal again soon.
    holding |= p.outcome == fleet::PlanOutcome::kYielding && r.goal.has_value();
  }
  const double since_s = (utime - last_replan_utime_) * 1e-6;
  if (utime < last_replan_utime_) return true;  // the clock changed (wall to sim time)
  if (deviated_ && since_s >= options_.min_replan_interval_s) {
    counters_.Increment("replans_deviation");
    return true;
  }
  if (holding && since_s >= options_.holding_replan_s) {
    counters_.Increment("replans_holding");
    return true;
  }
  return false;
}

void TrafficService::Update(int64_t utime, const std::vector<TrafficRobot>& robots) {
  if (!options_.enabled) return;
  if (NeedsReplan(utime, robots)) Replan(utime, robots);
  BreakDeadlock(utime, robots);
}

bool TrafficService::BreakDeadlock(int64_t utime, const std::vector<TrafficRobot>& robots) {
  const size_t n = plan_.robots.size();
  std::vector<Eigen::Vector2d> at(n, Eigen::Vector2d::Zero());
  std::vector<const TrafficRobot*> by_index(n, nullptr);
  for (const TrafficRobot& r : robots)
    if (auto it = index_.find(r.robot_id); it != index_.end() && it->second < n) {
      at[it->second] = r.position;
      by_index[it->second] = &r;
    }
  std::vector<int> waits(n, -1);
  for (size_t i = 0; i < n; ++i) {
    const fleet::PlanOutcome o = plan_.robots[i].outcome;
    if (!by_index[i] || (o != fleet::PlanOutcome::kPlanned && o != fleet::PlanOutcome::kYielding)) continue;
    waits[i] = execution_.BlockedBy(i);
    const auto& route = execution_.route(i);
    const int k = execution_.progress(i);
    if (waits[i] >= 0 || !by_index[i]->held_back || k >= static_cast<int>(route.size())) continue;
    // Allowed on but held back: it waits for the nearest robot ahead of it (toward its
    // next waypoint), within two cells.
    const Eigen::Vector2d ahead = route[k].position - at[i];
    double best = 2 * options_.traffic.cell_m;
    for (size_t j = 0; j < n; ++j) {
      const double d = (at[j] - at[i]).norm();
      if (j != i && by_index[j] && d < best && (at[j] - at[i]).dot(ahead) > 0) {
        best = d;
        waits[i] = static_cast<int>(j);
      }
    }
  }
  const std::vector<size_t> cycle = fleet::FindWaitCycle(waits);
  std::vector<std::string> ids;
  for (size_t i : cycle) ids.push_back(plan_.robots[i].robot_id);
  // Across re-plans (a holding robot elsewhere re-plans every holding_replan_s) the same
  // robots in the same order are the same cycle, until one of them moves on.
  bool moved_on = ids != cycle_;
  for (size_t c = 0; c < cycle.size() && !moved_on; ++c)
    moved_on = (at[cycle[c]] - cycle_from_[c]).norm() > 0.5 * options_.traffic.cell_m;
  if (moved_on) {
    // A new cycle (or none): watch it from now.
    cycle_ = ids;
    cycle_from_.clear();
    for (size_t i : cycle) cycle_from_.push_back(at[i]);
    cycle_since_utime_ = utime;
    return false;
  }
  if (cycle.empty() || (utime - cycle_since_utime_) * 1e-6 < options_.deadlock_s) return false;
  // A deadlock: the youngest task of the cycle (lowest priority, newest) is planned last;
  // when the same cycle comes back, the youngest of those not planned last already.
  auto demoted = [&](size_t i) {
    auto it = demoted_.find(plan_.robots[i].robot_id);
    return it != demoted_.end() && utime < it->second.first;
  };
  const bool all_demoted = std::all_of(cycle.begin(), cycle.end(), demoted);
  std::optional<size_t> last;
  for (size_t i : cycle) {
    if (demoted(i) && !all_demoted) continue;
    const TrafficRobot& a = *by_index[i];
    const TrafficRobot* b = last ? by_index[*last] : nullptr;
    if (!b || a.priority < b->priority || (a.priority == b->priority && a.since_utime > b->since_utime)) last = i;
  }
  const std::string& victim = plan_.robots[*last].robot_id;
  demoted_[victim] = {utime + static_cast<int64_t>(options_.demoted_s * 1e6), planned_for_[victim]};
  char for_s[32];
  std::snprintf(for_s, sizeof(for_s), " for %.1f s", (utime - cycle_since_utime_) * 1e-6);
  last_deadlock_.clear();
  for (const std::string& id : ids) last_deadlock_ += id + " -> ";
  last_deadlock_ += ids.front() + for_s + "; " + victim + " planned last";
  counters_.Increment("deadlocks");
  cycle_.clear();
  Replan(utime, robots);
  return true;
}

void TrafficService::Replan(int64_t utime, const std::vector<TrafficRobot>& robots) {
  std::vector<fleet::TrafficRequest> requests;
  index_.clear();
  planned_for_.clear();
  int lowest = 0;
  for (const TrafficRobot& r : robots) lowest = std::min(lowest, r.priority);
  for (const TrafficRobot& r : robots) {
    index_[r.robot_id] = requests.size();
    planned_for_[r.robot_id] = GoalKey(r);
    requests.push_back(r);
    // Planned last after a deadlock, while its goal is the same.
    if (auto it = demoted_.find(r.robot_id); it != demoted_.end()) {
      if (utime < it->second.first && it->second.second == GoalKey(r))
        requests.back().priority = lowest - 1;
      else
        demoted_.erase(it);
    }
  }

  plan_ = fleet::PlanTraffic(graph_, requests, utime, options_.traffic);
  execution_ = fleet::TrafficExecution(graph_, plan_, options_.traffic);
  for (size_t i = 0; i < robots.size(); ++i) execution_.Observe(i, robots[i].position);
  last_replan_utime_ = utime;
  deviated_ = false;
  counters_.Increment("replans");
  if (plan_.priority_rounds > 1) counters_.Increment("priority_swaps", plan_.priority_rounds - 1);
  for (const auto& p : plan_.robots) {
    if (p.outcome == fleet::PlanOutcome::kHolding) counters_.Increment("holding");
    if (p.outcome == fleet::PlanOutcome::kYielding) counters_.Increment("yields");
  }
}

fleet::PlanOutcome TrafficService::OutcomeOf(const std::string& id) const {
  auto it = index_.find(id);
  return it == index_.end() ? fleet::PlanOutcome::kIdle : plan_.robots[it->second].outcome;
}

bool TrafficService::Waiting(const std::string& id) const {
  auto it = index_.find(id);
  if (!options_.enabled || it == index_.end()) return false;
  const size_t i = it->second;
  const fleet::PlanOutcome o = plan_.robots[i].outcome;
  if (o == fleet::PlanOutcome::kHolding) return true;
  if (o != fleet::PlanOutcome::kPlanned && o != fleet::PlanOutcome::kYielding) return false;
  const int k = execution_.progress(i);
  return k < static_cast<int>(execution_.route(i).size()) && execution_.Allowed(i) <= k;
}

void TrafficService::Fill(const std::string& id, robot_directive_t* d) const {
  d->num_waypoints = 0;
  d->waypoints.clear();
  d->reservation_utime.clear();
  auto it = index_.find(id);
  if (!options_.enabled || it == index_.end()) return;
  const size_t i = it->second;
  const fleet::RobotPlan& p = plan_.robots[i];
  if (p.outcome == fleet::PlanOutcome::kIdle || p.nodes.empty()) return;
  auto add = [&](const Eigen::Vector2d& at, const Eigen::Vector2d& from, int64_t reservation) {
    pose2d_t w{};
    w.x_m = at.x();
    w.y_m = at.y();
    w.theta_rad = (at - from).norm() > 1e-6 ? std::atan2(at.y() - from.y(), at.x() - from.x()) : 0.0;
    d->waypoints.push_back(w);
    d->reservation_utime.push_back(reservation);
  };
  const Eigen::Vector2d start = graph_.Position(p.nodes.front());
  const auto& route = execution_.route(i);
  if (p.outcome == fleet::PlanOutcome::kHolding) {
    // It waits at its node (a static obstacle for the plan), not wherever it stopped.
    add(start, start, 0);
    add(start, start, kBlockedUtime);
  } else if (route.empty()) {
    add(start, start, 0);
  } else {
    const int allowed = execution_.Allowed(i);
    const int progress = execution_.progress(i);
    // The waypoints not entered yet; the last one when it is there (it goes on to its target).
    const int from = std::min<int>(progress, static_cast<int>(route.size()) - 1);
    auto planned = [&](int k) {
      return std::max<int64_t>(0, route[k].utime - static_cast<int64_t>(options_.plan_time_slack_s * 1e6));
    };
    // Not allowed on (yet): it waits at the node it is in (the plan's start, or the
    // waypoint it entered last), which is where the others' plans expect it. A robot whose
    // permission a re-plan withdrew while it drove therefore goes back to its node instead
    // of stopping between two (docs/traffic.md).
    if (progress < static_cast<int>(route.size()) && (allowed <= progress || planned(progress) > d->utime))
      add(progress == 0 ? start : route[progress - 1].position,
          progress <= 1 ? start : route[progress - 2].position, 0);
    for (int k = from; k < static_cast<int>(route.size()) &&
                       static_cast<int>(d->waypoints.size()) < robot_directive_t::MAX_NUM_WAYPOINTS;
         ++k) {
      const Eigen::Vector2d prev = k == 0 ? start : route[k - 1].position;
      add(route[k].position, prev, k < allowed ? planned(k) : kBlockedUtime);
    }
    // Moved aside while it has a task: it must wait at the end, not drive on to its target.
    if (p.outcome == fleet::PlanOutcome::kYielding && !planned_for_.at(id).empty())
      add(route.back().position, route.back().position, kBlockedUtime);
  }
  d->num_waypoints = static_cast<int32_t>(d->waypoints.size());
}

}  // namespace sonarfleet::server
