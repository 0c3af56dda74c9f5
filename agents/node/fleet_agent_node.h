#pragma once
// fleet-agent over LCM: localizes one robot with sonar MCL, navigates it to the goals
// of its directive (DIRECTIVE_<id>) or of its own patrol list, drives it through the
// driver's channels (DRIVE_<id>; the simulator's now, a serial driver later), and
// publishes STATUS_<id> (10 Hz), PARTICLES_<id> (2 Hz), PATH_<id> and HEARTBEAT. It
// follows SIM_CLOCK when there is one: in lockstep it answers every tick exactly once.
// It takes its robot's calibration from CALIBRATION_<id> (signed by the server) or a file
// (ApplyCalibration): the MCL's sonar mounts, the dead reckoning from the encoder ticks and
// the wheel speeds it asks the driver for then use the calibrated parameters.
#include <lcm/lcm-cpp.hpp>

#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "agents/node/agent_calibration.h"
#include "core/bridge/auth.h"
#include "core/common/counters.h"
#include "core/io/calibration_io.h"
#include "core/kinematics/diff_drive.h"
#include "core/localization/sonar_localizer.h"
#include "core/navigation/navigator.h"

namespace sonarfleet {
class robot_directive_t;
class calibration_t;
}

namespace sonarfleet::agents {

struct FleetAgentOptions {
  std::string robot_id;
  double status_period_s = 0.1;
  double particles_period_s = 0.5;
  int particles_published = 300;
  double control_period_s = 0.05;
  std::vector<navigation::Goal> patrol;  // goals to cycle through when no directive gives one
  localization::SonarLocalizerOptions localizer;
  navigation::NavigatorOptions navigator;
  uint64_t seed = 1;
  // Directives must be signed by a key of role "server" in fleet_keys, fresh and not
  // replayed (core/bridge/auth.h); allow_unsigned_directives accepts key id 0 too (for a
  // bench without a fleet server; counted as "unsigned_accepted").
  security::Keyring fleet_keys;
  security::ReplayGuardOptions replay;
  bool allow_unsigned_directives = false;
  int64_t map_version = 0;  // reported in STATUS_<id>: the fleet server's version, 0 for a map file
  // The map comes from the fleet server (a MapClient takes new versions by SetMap): while the
  // directive names a version the agent does not run, STATUS_<id> says ERROR_NO_MAP (unless
  // a worse error is to be told).
  bool maps_from_server = false;
  // Safe stop: once a valid directive has been taken (a server is in charge), none valid for
  // this long (agent clock) holds the robot where it is, keeping its task, and reports
  // ERROR_SERVER_TIMEOUT until the next valid directive. 0 s: never (patrol without server).
  double directive_timeout_s = 3.0;
  // Calibrations (CALIBRATION_<id>) must be signed by a server key of fleet_keys (unsigned
  // ones too with allow_unsigned_directives) and within these limits of the nominal model.
  CalibrationLimits calibration_limits;
  // false: CALIBRATION_<id> is not listened to (the nominal model stays unless
  // ApplyCalibration is called): fleet-agent --no-calibration, to measure what it buys.
  bool apply_served_calibration = true;
  // true: until a calibration of this robot is applied (served, or ApplyCalibrationFile) it
  // takes no task and reports ERROR_NO_CALIBRATION (the server then assigns it none): a
  // robot on nominal parameters localizes worse (README, *On the rig's map*). It still
  // localizes. fleet-agent --require-calibration.
  bool require_calibration = false;
  // The other robots' STATUS_<id> are heard: where a localized one is (heard within
  // peer_timeout_s of agent clock), an echo off it is not evidence against this robot's
  // own localization (SonarLocalizer::SetKnownRobots). Their footprint is taken as ours.
  bool hear_peers = true;
  double peer_timeout_s = 1.0;
  // With hear_peers: the path follower's avoidance also keeps clear of those robots'
  // footprints (Navigator::SetKnownRobots), not only of what its sonars hear of them.
  bool avoid_peers = true;
};

class FleetAgentNode {
 public:
  FleetAgentNode(lcm::LCM& lcm, const robot::RobotModel& model, const grid::OccupancyGrid& map,
                 std::shared_ptr<const localization::SonarRangeTable> table, const FleetAgentOptions& options);

  // One control step at utime: localization update when due, navigation, DRIVE and the
  // periodic messages. Called by SIM_CLOCK when the simulator runs, else by the main loop.
  void Tick(int64_t utime);
  // True while SIM_CLOCK messages arrive (the main loop then leaves ticking to them).
  bool follows_sim_clock() const { return last_clock_utime_ >= 0; }
  const Counters& rejected() const { return rejected_; }
  localization::MclEstimate estimate() const { return localizer_.estimate(); }
  const localization::SonarLocalizer& localizer() const { return localizer_; }
  double speed_cap_mps() const { return speed_cap_mps_; }  // the directive's, 0 = none
  navigation::NavState nav_state() const { return nav_state_; }
  int goals_reached() const { return goals_reached_; }
  // A newer map version (agents/node/map_client.h): the localizer keeps its particles
  // (SonarMcl::SetTable: a converged filter stays converged where the maps agree) and the
  // navigator plans on the new map.
  void SetMap(const grid::OccupancyGrid& map, std::shared_ptr<const localization::SonarRangeTable> table,
              int64_t version);
  const navigation::Navigator& navigator() const { return navigator_; }
  // Checks and applies a calibration of this robot (`source` names where it came from, for
  // the log line). The calibrated model is built from the nominal one: the same calibration
  // again changes nothing. The MCL keeps its particles. Returns false when refused (counted
  // as "calibration_<reason>", reason on stderr; the model in use stays).
  bool ApplyCalibration(const io::RobotCalibrationRecord& calibration, const std::string& source);
  // The same from a calibration YAML file (core/io/calibration_io.h); an unreadable file or
  // a wrong format version is counted as "calibration_unreadable".
  bool ApplyCalibrationFile(const std::string& path);
  // The model in use: the nominal one until a calibration is applied.
  const robot::RobotModel& model() const { return model_; }
  // calibrated_utime of the calibration in use, 0: nominal parameters.
  int64_t calibration_utime() const { return calibration_utime_; }
  int calibrations_applied() const { return calibrations_applied_; }
  // The map version the newest valid directive names (0: none named yet).
  int64_t directed_map_version() const { return directed_map_version_; }
  int64_t map_version() const { return options_.map_version; }

 private:
  void OnOdometry(const lcm::ReceiveBuffer* rbuf, const std::string& channel);
  void OnSonar(const lcm::ReceiveBuffer* rbuf, const std::string& channel);
  void OnClock(const lcm::ReceiveBuffer* rbuf, const std::string& channel);
  void OnDirective(const lcm::ReceiveBuffer* rbuf, const std::string& channel);
  void OnCalibration(const lcm::ReceiveBuffer* rbuf, const std::string& channel);
  void OnPeerStatus(const lcm::ReceiveBuffer* rbuf, const std::string& channel);
  std::vector<localization::KnownRobot> KnownPeers(int64_t utime) const;
  // The driver's wheels turn by the nominal model: the twist that makes them turn as the
  // calibrated model needs for `twist`.
  kinematics::Twist ForDriver(const kinematics::Twist& twist) const;
  void ReportLocalizationChange(int64_t utime);
  void PublishDrive(int64_t utime);
  void PublishStatus(int64_t utime);
  void PublishParticles(int64_t utime);
  void PublishPath(int64_t utime);
  void StartNextPatrolGoal();
  // Traffic: keeps the directive's reserved route (num_waypoints = 0: none, plan freely).
  bool TakeRoute(const robot_directive_t& d);
  // Gives the navigator the part of the route the robot may enter at utime (waits at the
  // waypoint before the first reservation still in the future).
  void ApplyRoute(int64_t utime);

  lcm::LCM& lcm_;
  const robot::RobotModel nominal_;
  robot::RobotModel model_;  // nominal_ with the calibration applied
  FleetAgentOptions options_;
  localization::SonarLocalizer localizer_;
  localization::MclState reported_state_ = localization::MclState::kUninitialized;
  localization::AuditCounts reported_audits_;  // what the rival audits said, as last reported
  navigation::Navigator navigator_;
  Counters rejected_;
  bridge::Verifier directive_verifier_;
  bridge::Verifier calibration_verifier_;
  int64_t calibration_utime_ = 0;
  bool calibrated_ = false;
  int calibrations_applied_ = 0;
  int64_t last_refused_calibration_utime_ = -1;  // refusals are logged once per calibration
  int64_t directed_map_version_ = 0;
  std::string drive_channel_;
  // Sensor state.
  bool have_odometry_ = false;
  geometry::Pose2 odom_pose_;
  // Dead reckoning from the encoder ticks with model_'s kinematics (the driver's pose uses
  // the nominal ones); its frame stays continuous when the calibration changes.
  std::optional<kinematics::TickOdometry> tick_odometry_;
  int tick_odometry_tpr_ = 0;
  int64_t last_ticks_left_ = 0, last_ticks_right_ = 0;
  kinematics::Twist measured_twist_;
  double distance_m_ = 0.0;
  // Control state.
  int64_t last_clock_utime_ = -1;
  int64_t last_tick_utime_ = -1;
  int64_t last_directive_utime_ = -1;  // agent clock when the last valid directive arrived
  bool server_timeout_ = false;        // holding for lack of directives (see directive_timeout_s)
  kinematics::Twist command_;
  double speed_cap_mps_ = 0.0;  // robot_directive_t::max_v_mps of the newest directive, 0 = none
  navigation::NavState nav_state_ = navigation::NavState::kIdle;
  int8_t error_code_ = 1;  // robot_status_t::ERROR_NONE
  std::string error_detail_;
  std::string task_id_;
  std::string finished_task_id_;  // a directive repeating a finished task does not restart it
  bool finished_ok_ = false;      // how it ended (status reports it until the next task)
  bool stopped_ = false;
  // The reserved route of the newest directive and what the navigator was last given.
  std::vector<Eigen::Vector2d> route_;
  std::vector<int64_t> route_utime_;
  std::vector<Eigen::Vector2d> applied_route_;  // the whole route when last applied
  size_t applied_allowed_ = 0;                  // how many of it were allowed then
  bool route_applied_ = false;
  struct Peer {
    Eigen::Vector2d position;
    int64_t heard_utime;  // agent clock
  };
  std::map<std::string, Peer> peers_;  // localized other robots, by id
  size_t patrol_index_ = 0;
  int goals_reached_ = 0;
  int64_t next_status_utime_ = 0, next_particles_utime_ = 0;
};

}  // namespace sonarfleet::agents
