#pragma once
// The fleet server's record of every task: the queue, who does what, and the full
// history. Pure: times come in as arguments; persistence (SQLite) lives in the server's
// io layer and replays the same calls. Task states follow task_status_t:
//   queued -> assigned -> active -> done | failed
//   queued/assigned/active <-> paused;  anything unfinished -> canceled
//   assigned/active -> queued again when the robot fails, is lost or times out
//   (re-dispatch), until max_attempts.
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "core/common/result.h"
#include "core/geometry/pose2.h"

namespace sonarfleet::fleet {

enum class TaskState { kQueued, kAssigned, kActive, kPaused, kDone, kFailed, kCanceled };
const char* TaskStateName(TaskState state);
inline bool IsFinished(TaskState s) {
  return s == TaskState::kDone || s == TaskState::kFailed || s == TaskState::kCanceled;
}

struct TaskSpec {
  std::string id;
  int priority = 0;                 // higher first; ties by submission time
  geometry::Pose2 target;           // map frame
  double tolerance_xy_m = 0.2;
  double tolerance_theta_rad = -1;  // < 0: any heading
  std::string robot_id;             // "" = any robot
  int64_t deadline_utime = 0;       // 0 = none
  std::string description;
  bool operator==(const TaskSpec& o) const;
};

struct TaskRecord {
  TaskSpec spec;
  TaskState state = TaskState::kQueued;
  int64_t submit_utime = 0;
  int64_t updated_utime = 0;
  std::string robot_id;  // assigned robot ("" while queued)
  int attempts = 0;      // assignments so far
  std::string reason;    // why it failed, was canceled or re-queued
  std::string requeued_from;  // the robot it was last taken from: another one tries first
};

struct TaskEvent {
  int64_t utime = 0;
  std::string task_id;
  TaskState state = TaskState::kQueued;
  std::string robot_id;
  std::string reason;
};

struct TaskBookOptions {
  int max_attempts = 3;  // a task re-queued this many times fails
};

class TaskBook {
 public:
  explicit TaskBook(const TaskBookOptions& options = {}) : options_(options) {}

  // A new task: true. The same id with the same spec again: false (idempotent resubmit).
  // The same id with a different spec, an empty id or a non-finite target: an error.
  Result<bool> Submit(const TaskSpec& spec, int64_t utime);
  Status Cancel(const std::string& id, int64_t utime, const std::string& reason);
  Status Pause(const std::string& id, int64_t utime);
  Status Resume(const std::string& id, int64_t utime);
  // Dispatch results and robot reports.
  Status Assign(const std::string& id, const std::string& robot_id, int64_t utime);
  Status MarkActive(const std::string& id, int64_t utime);
  Status Finish(const std::string& id, bool success, const std::string& reason, int64_t utime);
  // The assigned robot cannot go on (failed, lost, timed out): back to the queue, or
  // failed after max_attempts.
  Status Requeue(const std::string& id, const std::string& reason, int64_t utime);
  // Fails queued tasks whose deadline passed; returns their ids.
  std::vector<std::string> ExpireDeadlines(int64_t utime);

  // Queued tasks in dispatch order (priority desc, then submission time, then id).
  std::vector<const TaskRecord*> Queue() const;
  // The unfinished task assigned to a robot, or nullptr.
  const TaskRecord* TaskOf(const std::string& robot_id) const;
  const TaskRecord* Find(const std::string& id) const;
  const std::map<std::string, TaskRecord>& tasks() const { return tasks_; }
  const std::vector<TaskEvent>& history() const { return history_; }
  // Puts back what a store saved (a restarted server resumes where it was).
  void Restore(std::vector<TaskRecord> tasks, std::vector<TaskEvent> history);

 private:
  Status Transition(TaskRecord& t, TaskState to, int64_t utime, const std::string& reason);
  Result<TaskRecord*> Get(const std::string& id);

  TaskBookOptions options_;
  std::map<std::string, TaskRecord> tasks_;
  std::vector<TaskEvent> history_;
};

}  // namespace sonarfleet::fleet
