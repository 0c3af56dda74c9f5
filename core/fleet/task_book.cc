#include "core/fleet/task_book.h"

#include <algorithm>
#include <cmath>

namespace sonarfleet::fleet {

const char* TaskStateName(TaskState s) {
  switch (s) {
    case TaskState::kQueued: return "queued";
    case TaskState::kAssigned: return "assigned";
    case TaskState::kActive: return "active";
    case TaskState::kPaused: return "paused";
    case TaskState::kDone: return "done";
    case TaskState::kFailed: return "failed";
    case TaskState::kCanceled: return "canceled";
  }
  return "?";
}

bool TaskSpec::operator==(const TaskSpec& o) const {
  return id == o.id && priority == o.priority && target.x == o.target.x && target.y == o.target.y &&
         target.theta == o.target.theta && tolerance_xy_m == o.tolerance_xy_m &&
         tolerance_theta_rad == o.tolerance_theta_rad && robot_id == o.robot_id &&
         deadline_utime == o.deadline_utime && description == o.description;
}

Result<TaskRecord*> TaskBook::Get(const std::string& id) {
  auto it = tasks_.find(id);
  if (it == tasks_.end()) return Result<TaskRecord*>::Failure("no task '" + id + "'");
  return &it->second;
}

const TaskRecord* TaskBook::Find(const std::string& id) const {
  auto it = tasks_.find(id);
  return it == tasks_.end() ? nullptr : &it->second;
}

Status TaskBook::Transition(TaskRecord& t, TaskState to, int64_t utime, const std::string& reason) {
  if (IsFinished(t.state))
    return Status::Failure("task '" + t.spec.id + "' is already " + TaskStateName(t.state));
  t.state = to;
  t.updated_utime = utime;
  t.reason = reason;
  if (to == TaskState::kQueued && !t.robot_id.empty()) {
    t.requeued_from = t.robot_id;
    t.robot_id.clear();
  }
  history_.push_back({utime, t.spec.id, to, t.robot_id, reason});
  return OkStatus();
}

Result<bool> TaskBook::Submit(const TaskSpec& spec, int64_t utime) {
  if (spec.id.empty()) return Result<bool>::Failure("task id is empty");
  if (!spec.target.IsFinite() || !std::isfinite(spec.tolerance_xy_m) || spec.tolerance_xy_m <= 0)
    return Result<bool>::Failure("task '" + spec.id + "': target and tolerance must be finite, tolerance > 0");
  if (auto it = tasks_.find(spec.id); it != tasks_.end()) {
    if (it->second.spec == spec) return false;
    return Result<bool>::Failure("task '" + spec.id + "' exists with a different content");
  }
  TaskRecord t;
  t.spec = spec;
  t.submit_utime = t.updated_utime = utime;
  tasks_.emplace(spec.id, t);
  history_.push_back({utime, spec.id, TaskState::kQueued, "", "submitted"});
  return true;
}

Status TaskBook::Cancel(const std::string& id, int64_t utime, const std::string& reason) {
  auto t = Get(id);
  if (!t) return Status::Failure(t.error());
  return Transition(**t, TaskState::kCanceled, utime, reason);
}

Status TaskBook::Pause(const std::string& id, int64_t utime) {
  auto t = Get(id);
  if (!t) return Status::Failure(t.error());
  if ((*t)->state == TaskState::kPaused) return OkStatus();
  return Transition(**t, TaskState::kPaused, utime, "paused");
}

Status TaskBook::Resume(const std::string& id, int64_t utime) {
  auto t = Get(id);
  if (!t) return Status::Failure(t.error());
  if ((*t)->state != TaskState::kPaused) return Status::Failure("task '" + id + "' is not paused");
  // A paused task keeps its robot; it goes back to the queue only if it had none.
  return Transition(**t, (*t)->robot_id.empty() ? TaskState::kQueued : TaskState::kAssigned, utime, "resumed");
}

Status TaskBook::Assign(const std::string& id, const std::string& robot_id, int64_t utime) {
  auto t = Get(id);
  if (!t) return Status::Failure(t.error());
  if ((*t)->state != TaskState::kQueued) return Status::Failure("task '" + id + "' is not queued");
  if (!(*t)->spec.robot_id.empty() && (*t)->spec.robot_id != robot_id)
    return Status::Failure("task '" + id + "' must be done by " + (*t)->spec.robot_id);
  if (TaskOf(robot_id)) return Status::Failure("robot " + robot_id + " already has a task");
  (*t)->robot_id = robot_id;
  ++(*t)->attempts;
  return Transition(**t, TaskState::kAssigned, utime, "");
}

Status TaskBook::MarkActive(const std::string& id, int64_t utime) {
  auto t = Get(id);
  if (!t) return Status::Failure(t.error());
  if ((*t)->state == TaskState::kActive) return OkStatus();
  if ((*t)->state != TaskState::kAssigned) return Status::Failure("task '" + id + "' is not assigned");
  return Transition(**t, TaskState::kActive, utime, "");
}

Status TaskBook::Finish(const std::string& id, bool success, const std::string& reason, int64_t utime) {
  auto t = Get(id);
  if (!t) return Status::Failure(t.error());
  if ((*t)->robot_id.empty()) return Status::Failure("task '" + id + "' has no robot to finish it");
  return Transition(**t, success ? TaskState::kDone : TaskState::kFailed, utime, reason);
}

Status TaskBook::Requeue(const std::string& id, const std::string& reason, int64_t utime) {
  auto t = Get(id);
  if (!t) return Status::Failure(t.error());
  if ((*t)->attempts >= options_.max_attempts)
    return Transition(**t, TaskState::kFailed, utime, reason + " (after " + std::to_string((*t)->attempts) + " attempts)");
  return Transition(**t, TaskState::kQueued, utime, reason);
}

std::vector<std::string> TaskBook::ExpireDeadlines(int64_t utime) {
  std::vector<std::string> expired;
  for (auto& [id, t] : tasks_) {
    if (IsFinished(t.state) || t.spec.deadline_utime == 0 || utime <= t.spec.deadline_utime) continue;
    Transition(t, TaskState::kFailed, utime, "deadline passed");
    expired.push_back(id);
  }
  return expired;
}

void TaskBook::Restore(std::vector<TaskRecord> tasks, std::vector<TaskEvent> history) {
  tasks_.clear();
  for (auto& t : tasks) {
    const std::string id = t.spec.id;
    tasks_.emplace(id, std::move(t));
  }
  history_ = std::move(history);
}

std::vector<const TaskRecord*> TaskBook::Queue() const {
  std::vector<const TaskRecord*> q;
  for (const auto& [id, t] : tasks_)
    if (t.state == TaskState::kQueued) q.push_back(&t);
  std::sort(q.begin(), q.end(), [](const TaskRecord* a, const TaskRecord* b) {
    if (a->spec.priority != b->spec.priority) return a->spec.priority > b->spec.priority;
    if (a->submit_utime != b->submit_utime) return a->submit_utime < b->submit_utime;
    return a->spec.id < b->spec.id;
  });
  return q;
}

const TaskRecord* TaskBook::TaskOf(const std::string& robot_id) const {
  for (const auto& [id, t] : tasks_)
    if (!IsFinished(t.state) && t.robot_id == robot_id && !robot_id.empty()) return &t;
  return nullptr;
}

}  // namespace sonarfleet::fleet
