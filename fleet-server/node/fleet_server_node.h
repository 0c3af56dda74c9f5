#pragma once
// The fleet server's LCM node: takes signed tasks (TASK_SUBMIT) and commands
// (TASK_COMMAND), follows every robot's STATUS_<id>, assigns tasks optimally by path cost,
// re-dispatches when a robot fails, is lost, stuck or silent, and publishes each robot's
// signed desired state (DIRECTIVE_<id>, 2 Hz; slow near another robot) and every task's state (TASK_STATUS, on
// change and 1 Hz). Stateless protocol: a dropped packet or a late joiner needs nothing
// special. Every accepted change is in the task store before it is announced.
#include <lcm/lcm-cpp.hpp>

#include <map>
#include <memory>
#include <string>

#include "core/bridge/auth.h"
#include "core/common/counters.h"
#include "core/fleet/dispatcher.h"
#include "core/fleet/proximity_speed.h"
#include "core/fleet/robot_health.h"
#include "core/fleet/task_book.h"
#include "core/grid/occupancy_grid.h"
#include "core/io/task_store.h"
#include "core/planning/astar_planner.h"
#include "core/planning/costmap.h"
#include "core/planning/heuristic.h"
#include "fleet-server/node/dispatch_costs.h"
#include "fleet-server/node/map_service.h"
#include "fleet-server/node/traffic_service.h"

namespace sonarfleet::server {

struct FleetServerOptions {
  double directive_period_s = 0.5;
  double task_status_period_s = 1.0;
  double assigned_timeout_s = 30.0;  // assigned, but the robot never reports working on it
  double nominal_speed_mps = 0.3;    // turns path length into an ETA
  // Active, but no closer to the target by progress_m for this long (jammed by another
  // robot, localization flickering): the task is re-queued, and fails after the book's
  // attempts, instead of staying active forever.
  double no_progress_timeout_s = 60.0;
  double progress_m = 0.25;
  fleet::HealthOptions health;
  fleet::TaskBookOptions tasks;
  planning::CostmapOptions costmap;
  security::Keyring keys;  // needs a "server" key to sign directives
  security::ReplayGuardOptions replay;
  MapServiceOptions map_service;
  TrafficServiceOptions traffic;
  // Each directive's max_v_mps: slow with another localized robot near and ahead (both
  // as reported); max_v_mps <= 0: never capped.
  fleet::ProximitySpeedOptions proximity_speed;
  std::string map_description = "the server's --map";
};

class FleetServerNode {
 public:
  // `store` may be null (no persistence, for tests); otherwise its content is loaded.
  FleetServerNode(lcm::LCM& lcm, const grid::OccupancyGrid& map, io::TaskStore* store,
                  const FleetServerOptions& options, int64_t signer_start_seq);

  // Health, deadlines, dispatch and the periodic messages, at utime.
  void Tick(int64_t utime);
  bool follows_sim_clock() const { return sim_utime_ >= 0; }
  int64_t sim_utime() const { return sim_utime_; }
  const Counters& rejected() const { return rejected_; }
  const Counters& events() const { return events_; }
  const fleet::TaskBook& tasks() const { return book_; }
  const MapService& map_service() const { return *map_service_; }
  const TrafficService& traffic() const { return *traffic_; }

 private:
  struct Robot {
    fleet::RobotView view;
    bool localized = false;
    std::string reported_task;
    int8_t nav_state = 0;
    int8_t error_code = 0;
    std::string error_detail;
    std::string progress_task;  // the task best_distance_m is for
    double best_distance_m = 0;
    int64_t best_utime = 0;
  };
  void OnTaskSubmit(const lcm::ReceiveBuffer* rbuf, const std::string& channel);
  void OnTaskCommand(const lcm::ReceiveBuffer* rbuf, const std::string& channel);
  void OnStatus(const lcm::ReceiveBuffer* rbuf, const std::string& channel);
  void OnClock(const lcm::ReceiveBuffer* rbuf, const std::string& channel);
  void FollowReports(int64_t utime);
  void Dispatch(int64_t utime);
  void UpdateTraffic(int64_t utime);
  double PathCost(const geometry::Pose2& from, const geometry::Pose2& to);
  void PublishDirectives(int64_t utime);
  void PublishTaskStatus(const fleet::TaskRecord& t, int64_t utime);
  void PublishRejected(const std::string& task_id, int8_t reason, const std::string& detail, int64_t utime);
  void Save();
  int64_t Now() const { return now_utime_; }

  lcm::LCM& lcm_;
  io::TaskStore* store_;
  FleetServerOptions options_;
  planning::Costmap costmap_;
  planning::LandmarkHeuristic landmarks_;
  planning::AStarPlanner planner_;
  DispatchCosts dispatch_costs_;  // PathCost: one Dijkstra per target, not one A* per robot
  fleet::TaskBook book_;
  fleet::HealthTracker health_;
  bridge::Verifier verifier_;
  std::unique_ptr<bridge::Signer> signer_;
  std::unique_ptr<MapService> map_service_;  // serves `map` as version 1
  std::unique_ptr<TrafficService> traffic_;
  std::map<std::string, Robot> robots_;
  std::map<std::string, std::string> published_state_;
  Counters rejected_, events_;
  int64_t sim_utime_ = -1;
  int64_t now_utime_ = 0;
  int64_t next_directives_ = 0, next_task_status_ = 0;
};

}  // namespace sonarfleet::server
