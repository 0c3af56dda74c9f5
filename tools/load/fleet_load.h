#pragma once
// fleet-load's node: N simulated robots as one process, for the server-scale benchmark
// (issue 5 item 10, docs/server-scale.md). Each robot publishes what a fleet-agent
// publishes to the server: robot_status_t on STATUS_<id> at status_rate_hz (unsigned, like
// the agent today) and heartbeat_t on HEARTBEAT at 1 Hz, staggered evenly over the period
// as independent agents would be. Signed tasks go to TASK_SUBMIT at task_rate_hz; a robot
// whose DIRECTIVE_<id> carries a task reports NAV_FOLLOWING for task_drive_s, then
// NAV_ARRIVED at the target, like the agent. Inside a measurement window it records every
// directive (rate and gaps per robot, age on arrival), task assignment and completion
// latencies, and how many messages it sent.
#include <lcm/lcm-cpp.hpp>

#include <Eigen/Core>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "core/bridge/auth.h"
#include "core/geometry/pose2.h"

namespace sonarfleet::tools {

struct FleetLoadOptions {
  int robots = 100;
  double status_rate_hz = 10.0;
  double heartbeat_period_s = 1.0;
  double task_rate_hz = 1.0;  // signed tasks per second; 0 = none
  double task_drive_s = 3.0;  // "driving" time from taking a task to reporting arrival
  std::string id_prefix = "load";  // robot ids load0, load1, ...
};

struct LatencyStats {
  int count = 0;
  double p50_s = 0, p99_s = 0, max_s = 0;
};

struct FleetLoadReport {
  double window_s = 0;
  int robots = 0;
  int64_t statuses_sent = 0, heartbeats_sent = 0, tasks_sent = 0;  // in the window
  int64_t statuses_sent_total = 0;
  int64_t publish_errors = 0;  // statuses LCM failed to send (counted in statuses_sent_total)  // since start, to compare with what the server received
  double status_expected = 0;          // robots x rate x window
  int64_t directives = 0;              // received in the window, all robots
  int64_t directives_wrong_robot = 0;  // robot_id not the channel's, or undecodable
  int robots_without_directive = 0;
  double directive_hz_min = 0, directive_hz_mean = 0;
  double directive_gap_max_s = 0;  // longest interval between two directives of one robot (or window edge)
  LatencyStats directive_age;      // receive time - directive utime
  LatencyStats assign_latency;     // task submitted -> first directive carrying it
  LatencyStats done_latency;       // robot reports arrival -> TASK_STATUS succeeded
  int tasks_done = 0;              // TASK_STATUS succeeded received in the window
  int tasks_unfinished = 0;        // submitted in the window, old enough to be done, not succeeded
};

class FleetLoad {
 public:
  using Clock = std::function<int64_t()>;  // us; the time handlers stamp receptions with
  // `poses`: one per robot (where it stands); `targets`: task targets, used in turn.
  // `operator_key` signs tasks (none: no tasks are sent).
  FleetLoad(lcm::LCM& lcm, const FleetLoadOptions& options, std::vector<geometry::Pose2> poses,
            std::vector<Eigen::Vector2d> targets, std::optional<security::FleetKey> operator_key, Clock clock,
            int64_t start_utime);

  // Publishes every status, heartbeat and task due by utime.
  void Tick(int64_t utime);
  void StartWindow(int64_t utime);
  void EndWindow(int64_t utime);
  FleetLoadReport Report() const;
  const std::string& RobotId(int i) const { return robots_[i].id; }

 private:
  struct Robot {
    std::string id;
    geometry::Pose2 pose;
    std::string task_id;
    Eigen::Vector2d target{0, 0};
    int64_t task_start = 0;
    bool arrived = false;
    int64_t seq = 0;  // heartbeat
    // Window figures.
    int64_t directives = 0;
    int64_t last_directive = -1;
    double max_gap_s = 0;
  };
  struct TaskTimes {
    int64_t submitted = 0;
    int64_t first_directive = -1;
    int64_t arrived = -1;  // first status saying NAV_ARRIVED
    int64_t succeeded = -1;
  };
  void OnDirective(const lcm::ReceiveBuffer* rbuf, const std::string& channel);
  void OnTaskStatus(const lcm::ReceiveBuffer* rbuf, const std::string& channel);
  void PublishStatus(Robot& r, int64_t utime);
  void PublishHeartbeat(Robot& r, int64_t utime);
  void SubmitTask(int64_t utime);
  bool InWindow(int64_t t) const { return window_start_ >= 0 && t >= window_start_ && (window_end_ < 0 || t <= window_end_); }

  lcm::LCM& lcm_;
  FleetLoadOptions options_;
  std::vector<Robot> robots_;
  std::map<std::string, int> index_;
  std::vector<Eigen::Vector2d> targets_;
  std::unique_ptr<bridge::Signer> signer_;
  Clock clock_;
  int64_t start_;
  int64_t status_slot_ = 0, heartbeat_slot_ = 0, task_slot_ = 0;
  int64_t window_start_ = -1, window_end_ = -1;
  std::map<std::string, TaskTimes> tasks_;
  int64_t statuses_total_ = 0, publish_errors_ = 0;
  int64_t statuses_ = 0, heartbeats_ = 0, tasks_sent_ = 0, directives_ = 0, bad_directives_ = 0;
  std::vector<double> directive_age_s_;
};

// p50, p99 and max of samples (zeros when empty).
LatencyStats Summarize(std::vector<double> samples_s);

}  // namespace sonarfleet::tools
